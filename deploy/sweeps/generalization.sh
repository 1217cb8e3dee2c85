#!/usr/bin/env bash
# Generalization: each shipped one-robot policy on maps it was and was not
# trained on (the reference map, test1, test2 and the 32 dungeon test maps), greedy, beside the
# frontier and random-walk baselines on the same maps, starts and budget (1,000 steps, 60 m).
# Map symmetries used in training are off here: each map is evaluated as it is.
# Writes docs/results/generalization.md and the section of docs/experiments.md between the generalization markers.
# Usage: deploy/sweeps/generalization.sh [EPISODES]   (default 50)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin generalization 50 "$@"
plain() { sweep_experiment "$1" plain; }  # without map symmetries, paths absolute
{
  echo "Measured by \`deploy/sweeps/generalization.sh $episodes\` ($episodes episodes per row, greedy, each experiment's seed) on $(sweep_machine)."
  echo "One robot; 1,000 steps and 60 m."
  echo
  echo "| map | trained on | method | exploration rate | path per robot (m) | success | collisions | note |"
  echo "|---|---|---|---|---|---|---|---|"
  for m in "reference|$MAPS/seed/reference.txt" "test1|$MAPS/seed/test1.txt" "test2|$MAPS/seed/test2.txt" \
           "dungeon/test|$MAPS/dungeon/test"; do
    IFS='|' read -r map path <<< "$m"
    for p in "reference|reference" "reference, collision moves masked|reference_masked" \
             "reference + its 8 symmetries, egocentric, masked|reference_general" "dungeon/train (64 maps), egocentric|dungeon"; do
      IFS='|' read -r trained exp <<< "$p"
      plain "$X/$exp.pbtxt" > "$work/$exp.pbtxt"
      echo "  $map, trained on $trained" >&2
      "$M" eval --config "$work/$exp.pbtxt" --map "$path" --episodes "$episodes" --greedy --row "$map | $trained | mapless, greedy" --note ""
    done
    plain "$X/reference.pbtxt" > "$work/base.pbtxt"
    "$M" eval --config "$work/base.pbtxt" --map "$path" --episodes "$episodes" --baseline frontier --row "$map | - | frontier (Yamauchi)" --note ""
    "$M" eval --config "$work/base.pbtxt" --map "$path" --episodes "$episodes" --baseline random --row "$map | - | random walk" --note ""
  done
} > "$out.tmp"
sweep_publish generalization "$out"
