#!/usr/bin/env bash
# What shortens the simple maze's path: one robot trained from scratch (three seeds per arm) with
# the simple-maze experiment changed one way at a time (the robot's observation, its network,
# PPO's settings, the reward, the budget), greedy path against the exact optimum (`mapless
# optimum`, 4.96 m) and the target of 5.11 m (within 3 % of it).
# Writes docs/results/maze_path.md and docs/experiments.md's section between the maze-path markers.
# Usage: deploy/sweeps/maze_path.sh [EPISODES]   (default 50)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin maze_path 50 "${1:-}"

base="$work/base.pbtxt"
sweep_experiment "$X/simple_maze.pbtxt" | sed '/^ *policy:/d' > "$base"
# An arm: its name, what it changes, and sed expressions that make its experiment from the base
# (an empty one: the base as it is).
arms=(
  "control|-|"
  "range sectors|\`range_sectors: 24\`|s/^\( *\)mask_collision_moves: true/&\n\1range_sectors: 24/"
  "recurrent core|\`gru_hidden: 16\`|\$a ppo { network { gru_hidden: 16 } }"
  "sectors and core|both|s/^\( *\)mask_collision_moves: true/&\n\1range_sectors: 24/;\$a ppo { network { gru_hidden: 16 } }"
  "wider network|\`hidden: 128 hidden: 128\`|\$a ppo { network { hidden: 128 hidden: 128 } }"
  "longer horizon|\`gamma: 0.995\`|\$a ppo { gamma: 0.995 }"
  "less entropy|\`entropy_coef: 0.001\`|\$a ppo { entropy_coef: 0.001 }"
  "longer horizon, less entropy|\`gamma: 0.999 entropy_coef: 0.001\`|\$a ppo { gamma: 0.999 entropy_coef: 0.001 }"
  "more experience|\`num_envs: 16\`, 10 M steps|s/total_steps: [0-9]*/total_steps: 10000000/;\$a ppo { num_envs: 16 }"
  "one cost per idle step|\`old_position: -1\`, \`gamma: 0.999\`|s/old_position: -5/old_position: -1/;\$a ppo { gamma: 0.999 }"
  "a cost per move|\`distance_per_m: -5\` for the position costs, \`gamma: 0.999\`|s/old_position: -5/old_position: 0\n    distance_per_m: -5/;s/new_position: -1/new_position: 0/;\$a ppo { gamma: 0.999 }"
  "shipped policy fine-tuned|\`entropy_coef: 0\`, \`learning_rate: 1e-4\`|s|^robot {|robot {\n  init: \"$MAPLESS_ROOT/deploy/policies/simple_maze/robot0.ckpt\"|;\$a ppo { entropy_coef: 0 learning_rate: 0.0001 }"
)
{
  echo "Measured by \`deploy/sweeps/maze_path.sh $episodes\` on $(sweep_machine); $episodes episodes per row, greedy."
  echo
  echo "One robot on the simple maze, trained from scratch per seed ($(grep -m1 -o 'total_steps: [0-9]*' "$base" | cut -d' ' -f2) env steps"
  echo "unless the arm says otherwise), each arm changing the experiment one way. The exact optimum"
  echo "(\`mapless optimum\`) is $("$M" optimum --config "$base" --row x | awk -F'|' '{ gsub(/^ +| +$/, "", $4); print $4 }') m; the target is 5.11 m."
  echo
  echo "| arm | change | seed | success | path (m) | exploration rate | walls | robots |"
  echo "|---|---|---|---|---|---|---|---|"
  "$M" eval --config "$X/simple_maze.pbtxt" --episodes "$episodes" --greedy --json "$work/e.json" > /dev/null
  echo "| shipped policy | - | 1 | $(sweep_eval_stats "$work/e.json") |"
  for arm in "${arms[@]}"; do
    IFS='|' read -r name change edit <<< "$arm"
    if [ -n "$edit" ]; then sed -e "$edit" "$base" > "$work/arm.pbtxt"; else cp "$base" "$work/arm.pbtxt"; fi
    for seed in 1 2 3; do
      echo "  simple maze, $name, seed $seed" >&2
      "$M" train --config "$work/arm.pbtxt" --seed "$seed" --out "$work/run" > "$work/train.log"
      "$M" eval --config "$work/arm.pbtxt" --policy 0="$work/run/robot0.ckpt" --episodes "$episodes" --greedy \
        --json "$work/e.json" > /dev/null
      echo "| $name | $change | $seed | $(sweep_eval_stats "$work/e.json") |"
    done
  done
} > "$out.tmp"
sweep_publish maze-path "$out"
