#!/usr/bin/env bash
# The general network with the opening action (general_opening.pbtxt: its memory in the state and a
# fifth action that hands steps to the map-free explorer) beside the same explorer and learned
# choice with no network, and the frontier explorer, on the same starts and budgets (3,000 steps and
# 200 m a robot): the validation families, where it was chosen, then the test maps for the record,
# each with the share of the robots' steps the opening action moved.
# Writes docs/results/general_opening.md and the section of docs/experiments.md between the
# general-opening markers.
# Usage: deploy/sweeps/general_opening.sh [EPISODES [CHECKPOINT]]   (default 50 episodes a row;
# CHECKPOINT default the experiment's policy, deploy/policies/general_opening/robot0.ckpt)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin general_opening 50 "${1:-}"
policy="${2:-$MAPLESS_ROOT/deploy/policies/general_opening/robot0.ckpt}"
choice="$MAPLESS_ROOT/deploy/policies/openings/choice.pbtxt"
sweep_experiment "$X/general_opening.pbtxt" | sweep_budget 3000 200 > "$work/x.pbtxt"
row() {  # row LABEL MAP ROBOTS [KEY]: the network, the explorer with its choice and frontier on the same starts
  local label="$1" map="$2" n="$3"
  echo "  $label, $n robot(s)" >&2
  local common=(--config "$work/x.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --seed 1)
  "$M" eval "${common[@]}" --baseline frontier --json "$work/f.json" > /dev/null
  "$M" eval "${common[@]}" --baseline openings --greedy --openings-policy "$choice" --json "$work/l.json" > /dev/null
  "$M" eval "${common[@]}" --greedy --policy "0=$policy" --json "$work/n.json" > /dev/null
  local f share
  f="$(sweep_path_of "$work/f.json")"
  share=$(jq -r '.opening_action_share * 100 | round | "\(.) %"' "$work/n.json")
  echo "| $label | $n | network with the opening action (greedy) | $(sweep_eval_stats "$work/n.json") | $(sweep_ratio "$(sweep_path_of "$work/n.json")" "$f") | $share |"
  echo "| $label | $n | openings, learned choice (greedy) | $(sweep_eval_stats "$work/l.json") | $(sweep_ratio "$(sweep_path_of "$work/l.json")" "$f") | 100 % |"
  echo "| $label | $n | frontier (Yamauchi) | $(sweep_eval_stats "$work/f.json") | 1.00 | - |"
}
head="| family | robots | method | success | path per robot (m) | exploration rate | walls | robots hit | path ratio | opening action's steps |"
{
  echo "Measured by \`deploy/sweeps/general_opening.sh $episodes\` ($episodes episodes per row, seed 1) on $(sweep_machine),"
  echo "with the network \`${policy#"$MAPLESS_ROOT"/}\` and the choice \`${choice#"$MAPLESS_ROOT"/}\`."
  echo "Budgets: 3,000 steps and 200 m per robot. Path ratio: the method's path per robot over frontier's on the same starts."
  echo "Opening action's steps: the share of the robots' steps the map-free explorer moved (\`opening_action_share\`)."
  echo
  echo "$head"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  sweep_validation_rows row
  echo
  echo "**The test maps**, for the record (chosen on nothing here; the same budgets):"
  echo
  echo "${head/family/map}"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  sweep_test_rows row
} > "$out.tmp"
sweep_publish general-opening "$out"
