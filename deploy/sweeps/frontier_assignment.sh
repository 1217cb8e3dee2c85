#!/usr/bin/env bash
# How a frontier team shares out its frontiers: the nearest one no robot before has claimed
# (Yamauchi's rule as our tables ran it), MinPos (Bautin et al. 2012) and the utility discount
# (Burgard et al. 2005), all with teammate avoidance, 4 and 8 robots, on the same starts. The
# default is chosen on the validation family of generated buildings (40 x 30 to 120 x 80, never
# tested on); dungeon/test, the office and the held-out large buildings are reported beside it.
# Columns: exploration rate, path per robot, success, collisions (walls, robots), ticks per episode,
# and the makespan (ticks to finish, over the successful episodes).
# Writes docs/results/frontier_assignment.md and the section of docs/evaluation.md between the
# frontier-assignment markers.
# Usage: deploy/sweeps/frontier_assignment.sh [EPISODES]   (default 50)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin frontier_assignment 50 "$@"
sweep_experiment "$X/general.pbtxt" | sweep_budget 1000 60 > "$work/small.pbtxt"
sweep_experiment "$X/general.pbtxt" | sweep_budget 3000 200 > "$work/large.pbtxt"
{
  echo "Measured by \`deploy/sweeps/frontier_assignment.sh $episodes\` ($episodes episodes per row, seed 1) on $(sweep_machine)."
  echo "Budgets as in the general explorer's table (dungeon/test 1,000 steps and 60 m per robot; the rest 3,000"
  echo "steps and 200 m). Walls, robots: shares of episodes that ended with a robot moving into an obstacle,"
  echo "into another robot. Makespan: ticks to finish, mean over the successful episodes."
  echo
  echo "| map | robots | assignment | exploration rate | path per robot (m) | success | walls | robots | ticks | makespan |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  for spec in "validation buildings (20)|$MAPS/generated/validation|large" \
              "dungeon/test (32 maps)|$MAPS/dungeon/test|small" "office 100 x 60|$MAPS/large/office_100x60.txt|large" \
              "held-out buildings, large (20)|$MAPS/generated/test/large|large"; do
    IFS='|' read -r label map budget <<< "$spec"
    for n in 4 8; do
      echo "  $label, $n robots" >&2
      for a in nearest minpos utility; do
        "$M" eval --config "$work/$budget.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --baseline frontier \
          --frontier-assignment "$a" --json "$work/e.json" > /dev/null
        jq -r --arg l "$label" --arg n "$n" --arg a "$a" '"| \($l) | \($n) | \($a) | \(.exploration_rate.mean * 1000 | round / 1000) ± \(.exploration_rate.std * 1000 | round / 1000) | \(.path_length_m.mean * 100 | round / 100) ± \(.path_length_m.std * 100 | round / 100) | \(.success_rate * 100 | round / 100) | \(.wall_collision_rate * 100 | round / 100) | \(.robot_collision_rate * 100 | round / 100) | \(.steps.mean | round) | \(.makespan_steps.mean | round) |"' "$work/e.json"
      done
    done
  done
} > "$out.tmp"
sweep_publish frontier-assignment "$out"
