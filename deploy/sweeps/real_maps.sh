#!/usr/bin/env bash
# Maps nobody here made: Nav2's warehouse (simulator/maps/nav2/warehouse.yaml, 0.03 m per pixel,
# read onto 151 x 252 cells; `mapless map-info` shows how), one and four robots, the general
# explorer (deploy/experiments/general.pbtxt, greedy) beside the frontier explorer, the hand-made
# map-free explorer and the random walk, on the same starts. Budget per episode: 8,000 steps and
# 600 m per robot (its reachable area, 1,232 m^2, is five times the office's).
# Writes docs/results/real_maps.md and the section of docs/experiments.md between the real-maps
# markers.
# Usage: deploy/sweeps/real_maps.sh [EPISODES]   (default 10)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin real_maps 10 "$@"
sweep_experiment "$X/general.pbtxt" | sweep_budget 8000 600 > "$work/warehouse.pbtxt"
map="$MAPS/nav2/warehouse.yaml"
{
  echo "Measured by \`deploy/sweeps/real_maps.sh $episodes\` ($episodes episodes per row, seed 1) on $(sweep_machine)."
  echo "Nav2's warehouse map (0.03 m per pixel, trinary; 151 x 252 cells, 1,232 m^2 reachable), 8,000 steps and"
  echo "600 m per robot. Success: the team reached 93 % of the reachable area."
  echo
  echo "| map | robots | method | exploration rate | path per robot (m) | success | walls | robots | note |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for n in 1 4; do
    echo "  warehouse, $n robot(s)" >&2
    "$M" eval --config "$work/warehouse.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --greedy --split-collisions \
      --row "Nav2 warehouse | $n | mapless general, greedy" --note ""
    for b in frontier openings random; do
      label="frontier (Yamauchi)"
      [ "$b" = openings ] && label="openings (map-free, hand-made)"
      [ "$b" = random ] && label="random walk"
      "$M" eval --config "$work/warehouse.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --baseline "$b" \
        --split-collisions --row "Nav2 warehouse | $n | $label" --note ""
    done
  done
} > "$out.tmp"
sweep_publish real-maps "$out"
