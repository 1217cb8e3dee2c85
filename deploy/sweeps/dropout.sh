#!/usr/bin/env bash
# Training for robustness: the two-robot team's degradation under message
# loss, for the shipped both-learning policies and for the same policies fine-tuned with message
# dropout (deploy/experiments/reference_2robots_dropout.pbtxt: 20 M more env steps with half of the
# trajectory messages lost). Bernoulli loss in the communication module at 0 to 100 %, greedy, in
# one process (`mapless eval`; the distributed processes give the same episodes: the parity tests).
# Writes docs/results/dropout.md and the section of docs/experiments.md between the dropout markers.
# Usage: deploy/sweeps/dropout.sh [EPISODES]   (default 50)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin dropout 50 "$@"
{
  echo "Measured by \`deploy/sweeps/dropout.sh $episodes\` ($episodes episodes per row, greedy, seed 1) on $(sweep_machine)."
  echo "Two robots, reference map, 1,000 steps and 60 m."
  echo
  echo "| trained | loss | method | exploration rate | path per robot (m) | success | collisions | note |"
  echo "|---|---|---|---|---|---|---|---|"
  for t in "without dropout|reference_2robots_both" "with 50 % message dropout|reference_2robots_dropout"; do
    IFS='|' read -r label exp <<< "$t"
    for p in 0 0.1 0.25 0.5 0.75 0.9 1.0; do
      sweep_experiment "$X/$exp.pbtxt" | sed '/^comm {/d' > "$work/exp.pbtxt"
      echo "comm { bernoulli { p: $p } }" >> "$work/exp.pbtxt"
      echo "  $label, loss $p" >&2
      "$M" eval --config "$work/exp.pbtxt" --episodes "$episodes" --greedy --row "$label | $p | mapless, greedy" --note ""
    done
  done
} > "$out.tmp"
sweep_publish dropout "$out"
