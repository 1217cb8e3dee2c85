#!/usr/bin/env bash
# The map-free explorer's learned choice of opening (`mapless train-openings`) beside the hand rule
# it starts from and the frontier explorer, on the same starts and budgets (3,000 steps and 200 m a
# robot, the experiment openings_learned.pbtxt): the validation families, where it is chosen, then
# the test maps for the record.
# Writes docs/results/openings_learned.md and the section of docs/experiments.md between the
# openings_learned markers.
# Usage: deploy/sweeps/openings_learned.sh [EPISODES [POLICY]]   (default 50 episodes a row; POLICY
# default deploy/policies/openings/choice.pbtxt, as `mapless train-openings` wrote it)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin openings_learned 50 "${1:-}"
policy="${2:-$MAPLESS_ROOT/deploy/policies/openings/choice.pbtxt}"
G="$MAPS/generated"
sweep_experiment "$X/openings_learned.pbtxt" > "$work/x.pbtxt"
row() {  # row LABEL MAP ROBOTS: the hand rule, the learned choice and frontier on the same starts
  local label="$1" map="$2" n="$3"
  echo "  $label, $n robot(s)" >&2
  "$M" eval --config "$work/x.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --baseline frontier --json "$work/f.json" > /dev/null
  "$M" eval --config "$work/x.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --baseline openings --json "$work/h.json" > /dev/null
  "$M" eval --config "$work/x.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --baseline openings --greedy \
    --openings-policy "$policy" --json "$work/l.json" > /dev/null
  echo "| $label | $n | openings, hand rule | $(sweep_eval_stats "$work/h.json") | $(sweep_ratio "$(sweep_path_of "$work/h.json")" "$(sweep_path_of "$work/f.json")") |"
  echo "| $label | $n | openings, learned choice (greedy) | $(sweep_eval_stats "$work/l.json") | $(sweep_ratio "$(sweep_path_of "$work/l.json")" "$(sweep_path_of "$work/f.json")") |"
  echo "| $label | $n | frontier (Yamauchi) | $(sweep_eval_stats "$work/f.json") | 1.00 |"
}
{
  echo "Measured by \`deploy/sweeps/openings_learned.sh $episodes\` ($episodes episodes per row, seed 1) on $(sweep_machine),"
  echo "with the policy \`${policy#"$MAPLESS_ROOT"/}\` ($(sed -n 's/^env_steps: //p' "$policy") team steps of training)."
  echo "Budgets: 3,000 steps and 200 m per robot. Path ratio: the method's path per robot over frontier's on the same starts."
  echo
  echo "| family | robots | method | success | path per robot (m) | exploration rate | walls | robots hit | path ratio |"
  echo "|---|---|---|---|---|---|---|---|---|"
  sweep_validation_rows row
  echo
  echo "**The test maps**, for the record (chosen on nothing here; the same budgets):"
  echo
  echo "| map | robots | method | success | path per robot (m) | exploration rate | walls | robots hit | path ratio |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for spec in "dungeon/test (32 maps)|$MAPS/dungeon/test|1" "test1|$MAPS/seed/test1.txt|1" "test2|$MAPS/seed/test2.txt|1" \
              "office 100 x 60|$MAPS/large/office_100x60.txt|4" "held-out buildings, large (20)|$G/test/large|4"; do
    IFS='|' read -r label map n <<< "$spec"
    row "$label" "$map" "$n"
  done
} > "$out.tmp"
sweep_publish openings_learned "$out"
