#!/usr/bin/env bash
# The memory curve of both map-free explorers: success and path ratio (path per robot over the
# frontier explorer's, on the same starts) against the memory's size, viewpoints K from 4 to 512,
# every viewpoint in every message (and in teams K = 128 to 1,024 sending 48 a tick), with the
# bytes each robot broadcasts per tick. The hand rule (`--baseline openings`) and the shipped
# learned choice of opening (`--openings-policy`, greedy) on the experiment openings_learned.pbtxt (3,000 steps and 200 m a robot), the validation families
# only: the small one (100 buildings of 36 x 24 to 48 x 30) and the wide one (20 buildings of
# 40 x 30 to 120 x 80), one robot and four, and the large one (40 buildings of 100 x 60 to
# 120 x 80) with four.
# Writes docs/results/memory_curve.md and the section of docs/experiments.md between the
# memory_curve markers.
# Usage: deploy/sweeps/memory_curve.sh [EPISODES [POLICY]]   (default 50 episodes a row; POLICY
# default deploy/policies/openings/choice.pbtxt)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin memory_curve 50 "${1:-}"
policy="${2:-$MAPLESS_ROOT/deploy/policies/openings/choice.pbtxt}"
G="$MAPS/generated"
success_of() { jq -r '.success_rate * 100 | round / 100' "$1"; }
sweep_experiment "$X/openings_learned.pbtxt" > "$work/f.pbtxt"
declare -A bytes  # K/B: the bytes of a team's message, whatever the family and team size of the row
{
  echo "Measured by \`deploy/sweeps/memory_curve.sh $episodes\` ($episodes episodes per row, seed 1) on $(sweep_machine),"
  echo "with the policy \`${policy#"$MAPLESS_ROOT"/}\` (trained with K = 128, 48 sent a tick; the experiment now keeps 512). Budgets: 3,000 steps and"
  echo "200 m per robot. Every row sends all K viewpoints a tick unless it says otherwise (with the 50-point trajectory and 32 openings: the bytes"
  echo "column, \`message_bytes_per_robot_per_tick\`). Ratio: path per robot over frontier's on the same starts."
  echo
  echo "| family | robots | viewpoints K | bytes per robot per tick | hand rule: success | path (m) | ratio | learned choice: success | path (m) | ratio |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  for spec in "validation_small|1" "validation_small|4" "validation|1" "validation|4" "validation_large|4"; do
    IFS='|' read -r family n <<< "$spec"
    echo "  $family, $n robot(s): frontier" >&2
    "$M" eval --config "$work/f.pbtxt" --map "$G/$family" --robots "$n" --episodes "$episodes" --baseline frontier --json "$work/f.json" > /dev/null
    sizes="4/4 8/8 16/16 32/32 64/64 128/128 256/256 512/512"
    # In a team, the largest memories also sending 48 viewpoints a tick, in turn (one robot sends nothing).
    [ "$n" -gt 1 ] && sizes="$sizes 128/48 256/48 512/48 1024/48"
    for kb in $sizes; do
      k="${kb%/*}" b="${kb#*/}"
      echo "  $family, $n robot(s), K = $k, $b sent a tick" >&2
      # The experiment's own seen block gives way to this one.
      sweep_experiment "$X/openings_learned.pbtxt" | sed -e '/^  seen {/,/^  }/d' |
        sed -e "s|^exploration {|exploration {\n  seen { viewpoints: $k broadcast_viewpoints: $b }|" > "$work/k.pbtxt"
      if [ -z "${bytes[$kb]:-}" ]; then
        "$M" eval --config "$work/k.pbtxt" --map "$G/$family" --robots 2 --episodes 1 --baseline openings --json "$work/b.json" > /dev/null
        bytes[$kb]="$(jq -r '.message_bytes_per_robot_per_tick' "$work/b.json")"
      fi
      "$M" eval --config "$work/k.pbtxt" --map "$G/$family" --robots "$n" --episodes "$episodes" --baseline openings --json "$work/h.json" > /dev/null
      "$M" eval --config "$work/k.pbtxt" --map "$G/$family" --robots "$n" --episodes "$episodes" --baseline openings --greedy \
        --openings-policy "$policy" --json "$work/l.json" > /dev/null
      echo "| $family | $n | $k$([ "$b" = "$k" ] || echo ", $b sent") | ${bytes[$kb]} | $(success_of "$work/h.json") | $(sweep_path_of "$work/h.json" | xargs printf '%.1f') | $(sweep_ratio "$(sweep_path_of "$work/h.json")" "$(sweep_path_of "$work/f.json")") | $(success_of "$work/l.json") | $(sweep_path_of "$work/l.json" | xargs printf '%.1f') | $(sweep_ratio "$(sweep_path_of "$work/l.json")" "$(sweep_path_of "$work/f.json")") |"
    done
    echo "| $family | $n | frontier (full shared map) | - | $(success_of "$work/f.json") | $(sweep_path_of "$work/f.json" | xargs printf '%.1f') | 1.00 | | | |"
  done
} > "$out.tmp"
sweep_publish memory_curve "$out"
