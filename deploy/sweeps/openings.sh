#!/usr/bin/env bash
# The memory of what was seen and the hand-made map-free explorer that reads it
# (`mapless eval --baseline openings`), beside the frontier explorer on the same starts and budgets:
# 1. the memory curve: success and path against the memory's size (viewpoints K from 4 to 256,
#    all of them in every message, and K of 64 to 256 sending 48 a message in turn), with the bytes
#    each robot broadcasts per tick, on the small validation family (one robot and four robots) and,
#    for the sizes that matter there, on the wide validation family (30 episodes a row);
# 2. how a sector's beams become its range (the compression), on the same family;
# 3. the test maps of the general explorer's targets, for the record (chosen on nothing here).
# Designs are chosen on parts 1 and 2 only (validation buildings).
# Writes docs/results/openings.md and the section of docs/experiments.md between the openings markers.
# Usage: deploy/sweeps/openings.sh [EPISODES [LARGE_EPISODES]]   (default 100; LARGE_EPISODES, for the office and
# the large held-out buildings, default EPISODES: there the memory's rules, with three teammates' memories
# to merge, cost milliseconds per robot per step, against microseconds for the frontier explorer)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin openings 100 "${1:-}"
large_episodes="${2:-$episodes}"
G="$MAPS/generated"
VAL="$G/validation_small"

config() {  # config STEPS MAX_PATH_M [SEEN_FIELDS] > file: the general experiment with this budget and memory
  sweep_experiment "$X/general.pbtxt" | sweep_budget "$1" "$2" |
    sed -e "s|^exploration {|exploration {\n  seen { ${3:-} }|"
}

# stats JSON: success | path | rate | walls | robots
stats() { sweep_eval_stats "$1"; }

config 1000 60 > "$work/small.pbtxt"
config 3000 200 > "$work/large.pbtxt"
{
  echo "Measured by \`deploy/sweeps/openings.sh $episodes $large_episodes\` ($episodes episodes per row, seed 1) on $(sweep_machine)."
  echo "The small validation family (\`simulator/maps/generated/validation_small\`, 100 buildings of 36 x 24 to"
  echo "48 x 30 cells), 1,000 steps and 60 m per robot, the frontier explorer on the same starts. Path ratio:"
  echo "the hand-made explorer's path per robot over frontier's. Bytes: what each robot broadcasts per tick"
  echo "in a team (its 50-point trajectory as floats and the memory packed: \`message_bytes_per_robot_per_tick\`)."
  echo
  echo "**The memory curve** (24 sectors by their nearest return, 32 openings; the wide validation family,"
  echo "100 buildings of 20 x 15 to 120 x 80 cells, with 3,000 steps and 200 m per robot and 30 episodes a row):"
  echo
  curve_row() {  # curve_row FAMILY N K B EPISODES CFG_BUDGET...
    local family="$1" n="$2" k="$3" b="$4" count="$5"
    shift 5
    echo "  memory curve: ${family##*/}, $n robot(s), K = $k, $b a message" >&2
    config "$@" "viewpoints: $k broadcast_viewpoints: $b" > "$work/k.pbtxt"
    # The bytes of a team's message, whatever the team size of the row.
    "$M" eval --config "$work/k.pbtxt" --map "$family" --robots 2 --episodes 1 --baseline openings --json "$work/b.json" > /dev/null
    "$M" eval --config "$work/k.pbtxt" --map "$family" --robots "$n" --episodes "$count" --baseline openings --json "$work/o.json" > /dev/null
    echo "| ${family##*/} | $n | $k | $b | $(jq -r '.message_bytes_per_robot_per_tick' "$work/b.json") | $(stats "$work/o.json") | $(jq -r '.success_rate * 1000 | round / 1000' "$work/f.json") | $(sweep_path_of "$work/f.json" | xargs printf '%.2f') | $(sweep_ratio "$(sweep_path_of "$work/o.json")" "$(sweep_path_of "$work/f.json")") |"
  }
  echo "| family | robots | viewpoints K | sent a tick | bytes per robot per tick | success | path per robot (m) | exploration rate | walls | robots hit | frontier success | frontier path (m) | path ratio |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
  for n in 1 4; do
    "$M" eval --config "$work/small.pbtxt" --map "$VAL" --robots "$n" --episodes "$episodes" --baseline frontier --json "$work/f.json" > /dev/null
    for k in 4 8 16 32 48 64 128 256; do curve_row "$VAL" "$n" "$k" "$k" "$episodes" 1000 60; done
    for k in 64 128 256; do curve_row "$VAL" "$n" "$k" 48 "$episodes" 1000 60; done
  done
  wide_episodes=30
  for n in 1 4; do
    "$M" eval --config "$work/large.pbtxt" --map "$G/validation_wide" --robots "$n" --episodes "$wide_episodes" --baseline frontier --json "$work/f.json" > /dev/null
    for kb in "48 48" "128 128" "128 48"; do
      read -r k b <<< "$kb"
      curve_row "$G/validation_wide" "$n" "$k" "$b" "$wide_episodes" 3000 200
    done
  done
  echo
  echo "**The compression of a sector** (one robot, K = 48, all sent): the q-quantile of its beams' ranges"
  echo "(\`exploration.seen.sector_quantile\`; 0 = the nearest return) and the number of sectors:"
  echo
  echo "| sectors | quantile | bytes per robot per tick | success | path per robot (m) | exploration rate | walls | robots hit |"
  echo "|---|---|---|---|---|---|---|---|"
  for spec in "24 0" "24 0.25" "24 0.5" "12 0" "72 0"; do
    read -r s q <<< "$spec"
    echo "  compression: $s sectors, quantile $q" >&2
    config 1000 60 "viewpoints: 48 sectors: $s sector_quantile: $q" > "$work/c.pbtxt"
    "$M" eval --config "$work/c.pbtxt" --map "$VAL" --robots 2 --episodes 1 --baseline openings --json "$work/b.json" > /dev/null
    "$M" eval --config "$work/c.pbtxt" --map "$VAL" --robots 1 --episodes "$episodes" --baseline openings --json "$work/o.json" > /dev/null
    echo "| $s | $q | $(jq -r '.message_bytes_per_robot_per_tick' "$work/b.json") | $(stats "$work/o.json") |"
  done
  echo
  echo "**The test maps** of the general explorer's targets (the default memory: K = 128, 48 sent a tick; the general network's rows are in"
  echo "[its table](#the-general-explorer-one-network-for-unseen-buildings-and-any-team-size)):"
  echo
  echo "Episodes per row: $episodes; the office and the large held-out buildings: $large_episodes."
  echo
  echo "| map | robots | method | success | path per robot (m) | exploration rate | walls | robots hit |"
  echo "|---|---|---|---|---|---|---|---|"
  for spec in "dungeon/test (32 maps)|$MAPS/dungeon/test|small|1" "test1|$MAPS/seed/test1.txt|small|1" \
              "test2|$MAPS/seed/test2.txt|small|1" "reference|$MAPS/seed/reference.txt|small|8" \
              "dungeon/test (32 maps)|$MAPS/dungeon/test|small|8" "office 100 x 60|$MAPS/large/office_100x60.txt|large|4" \
              "held-out buildings, large (20)|$G/test/large|large|4"; do
    IFS='|' read -r label map budget n <<< "$spec"
    echo "  $label, $n robot(s)" >&2
    count="$episodes"
    [ "$budget" = large ] && count="$large_episodes"
    for b in openings frontier; do
      "$M" eval --config "$work/$budget.pbtxt" --map "$map" --robots "$n" --episodes "$count" --baseline "$b" --json "$work/t.json" > /dev/null
      name="openings (map-free, hand-made)"
      [ "$b" = frontier ] && name="frontier (Yamauchi)"
      echo "| $label | $n | $name | $(stats "$work/t.json") |"
    done
  done
} > "$out.tmp"
sweep_publish openings "$out"
