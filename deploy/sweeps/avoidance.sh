#!/usr/bin/env bash
# Teammate avoidance of the baselines: the frontier explorer and the random walk with
# `--teammate-avoidance off` (as every table before 2026-12-24 measured them: nothing keeps a robot
# out of its teammates' cells) and `on` (the default: never into or next to a teammate's last heard
# position), frontier with its nearest-unclaimed rule as before, on the general explorer's settings and budgets (deploy/sweeps/general.sh), same starts.
# Writes docs/results/avoidance.md and the section of docs/evaluation.md between the
# teammate-avoidance markers.
# Usage: deploy/sweeps/avoidance.sh [EPISODES]   (default 50)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin avoidance 50 "$@"
sweep_experiment "$X/general.pbtxt" | sweep_budget 1000 60 > "$work/small.pbtxt"
sweep_experiment "$X/general.pbtxt" | sweep_budget 3000 200 > "$work/large.pbtxt"
{
  echo "Measured by \`deploy/sweeps/avoidance.sh $episodes\` ($episodes episodes per row, seed 1) on $(sweep_machine)."
  echo "Budgets as in the general explorer's table: 40 x 25 and 40 x 30 maps 1,000 steps and 60 m per robot;"
  echo "the office and the held-out large buildings 3,000 steps and 200 m. Walls, robots: shares of episodes"
  echo "that ended with a robot moving into an obstacle, into another robot (an episode ends at its first"
  echo "collision)."
  echo
  echo "| map | robots | method | exploration rate | path per robot (m) | success | walls | robots | note |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for spec in "reference|$MAPS/seed/reference.txt|small|8" "dungeon/test (32 maps)|$MAPS/dungeon/test|small|4" \
              "dungeon/test (32 maps)|$MAPS/dungeon/test|small|8" "office 100 x 60|$MAPS/large/office_100x60.txt|large|4" \
              "held-out buildings, large (20)|$MAPS/generated/test/large|large|4"; do
    IFS='|' read -r label map budget n <<< "$spec"
    echo "  $label, $n robots" >&2
    for b in frontier random; do
      name="frontier (Yamauchi)"
      [ "$b" = random ] && name="random walk"
      for avoid in off on; do
        "$M" eval --config "$work/$budget.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --baseline "$b" \
          --frontier-assignment nearest --teammate-avoidance "$avoid" --split-collisions --row "$label | $n | $name, avoidance $avoid" --note ""
      done
    done
  done
} > "$out.tmp"
sweep_publish teammate-avoidance "$out"
