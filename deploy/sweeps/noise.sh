#!/usr/bin/env bash
# Sensor and pose uncertainty: the reference map with 1 robot (the masked
# one-robot policy) and 2 robots (both-learning policies), as laser range noise, beam dropout and
# pose drift (dead reckoning) grow; the frontier baseline beside each row, with the same noise
# (it maps from the noisy scans and plans from the drifting pose, as the agents act on them).
# None of the policies saw noise in training. In one process (`mapless eval`).
# Writes docs/results/noise.md and the section of docs/experiments.md between the noise markers.
# Usage: deploy/sweeps/noise.sh [EPISODES]   (default 20)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin noise 20 "$@"

# An experiment file with `setting` added to its world block, paths made absolute.
variant() {  # variant BASE SETTING > file
  sweep_experiment "$1" | sed -e "s|^world {|world {\n  $2|"
}

{
  echo "Measured by \`deploy/sweeps/noise.sh $episodes\` ($episodes episodes per row, each experiment's seed) on $(sweep_machine)."
  echo "Reference map, 1,000 steps and 60 m per"
  echo "robot. Range noise: Gaussian, std in metres, on every beam; dropout: the probability a beam reads"
  echo "nothing (the maximum range); pose drift: each axis's error after 1 m travelled, growing with the"
  echo "square root of the distance (so about 3 x that after a 10 m path)."
  echo
  echo "| robots | uncertainty | method | exploration rate | path per robot (m) | success | collisions | note |"
  echo "|---|---|---|---|---|---|---|---|"
  for team in "1|$X/reference_masked.pbtxt" "2|$X/reference_2robots_both.pbtxt"; do
    IFS='|' read -r n base <<< "$team"
    for setting in "|none" \
                   "range_noise_std_m: 0.02|range noise 0.02 m" "range_noise_std_m: 0.05|range noise 0.05 m" \
                   "range_noise_std_m: 0.1|range noise 0.1 m" "range_noise_std_m: 0.2|range noise 0.2 m" \
                   "beam_dropout: 0.1|beam dropout 10 %" "beam_dropout: 0.25|beam dropout 25 %" \
                   "beam_dropout: 0.5|beam dropout 50 %" \
                   "pose_drift_std_m: 0.02|pose drift 0.02 m/m" "pose_drift_std_m: 0.05|pose drift 0.05 m/m" \
                   "pose_drift_std_m: 0.1|pose drift 0.1 m/m" "pose_drift_std_m: 0.2|pose drift 0.2 m/m"; do
      IFS='|' read -r line label <<< "$setting"
      cfg="$work/noise.pbtxt"
      variant "$base" "$line" > "$cfg"
      echo "  $n robot(s), $label" >&2
      "$M" eval --config "$cfg" --episodes "$episodes" --greedy --row "$n | $label | mapless, greedy" --note ""
      "$M" eval --config "$cfg" --episodes "$episodes" --baseline frontier --row "$n | $label | frontier (Yamauchi)" --note ""
    done
  done
} > "$out.tmp"
sweep_publish noise "$out"
