#!/usr/bin/env bash
# Reward shaping for coverage efficiency (the dissertation's future work), measured as an ablation:
#   1. one robot on the simple maze, trained from scratch with a cost per metre moved
#      (reward distance_per_m) of 0, -2.5 and -5, three seeds each, greedy path against the
#      exact optimum (`mapless optimum`);
#   2. the general explorer fine-tuned from its shipped network for the same number of env steps
#      with its own reward (the control), a distance cost, an overlap cost (teammate_position: a
#      step onto a cell another robot has visited), and with the reward unchanged but a centralised
#      critic (team.centralized_critic); evaluated on the validation family of generated buildings
#      (never a test map), teams of 1 and 4, beside frontier.
# Writes docs/results/reward_shaping.md and docs/experiments.md's section between the
# reward-shaping markers.
# Usage: deploy/sweeps/reward_shaping.sh [EPISODES [FINE_TUNE_STEPS]]   (default 50, 10000000)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin reward_shaping 50 "${1:-}"
steps="${2:-10000000}"
V="$MAPS/generated/validation"

{
  echo "Measured by \`deploy/sweeps/reward_shaping.sh $episodes $steps\` on $(sweep_machine); $episodes episodes per row, greedy."
  echo
  echo "**One robot, simple maze, trained from scratch** ($(grep -m1 -o 'total_steps: [0-9]*' "$X/simple_maze.pbtxt" | cut -d' ' -f2) env steps"
  echo "per run, the experiment's reward otherwise). The exact optimum (\`mapless optimum\`) is $("$M" optimum --config "$X/simple_maze.pbtxt" --row x | awk -F'|' '{ gsub(/^ +| +$/, "", $4); print $4 }') m."
  echo
  echo "| distance_per_m | seed | success | path (m) | exploration rate | walls | robots |"
  echo "|---|---|---|---|---|---|---|"
  for cost in 0 -2.5 -5; do
    extra=""
    [ "$cost" = 0 ] || extra="distance_per_m: $cost"
    sweep_add_lines "$X/simple_maze.pbtxt" "old_position: -5" "$extra" | sed '/^ *policy:/d' > "$work/maze.pbtxt"
    for seed in 1 2 3; do
      echo "  simple maze, distance_per_m $cost, seed $seed" >&2
      "$M" train --config "$work/maze.pbtxt" --seed "$seed" --out "$work/maze_${cost}_$seed" > "$work/train.log"
      "$M" eval --config "$work/maze.pbtxt" --policy 0="$work/maze_${cost}_$seed/robot0.ckpt" --episodes "$episodes" \
        --greedy --json "$work/e.json" > /dev/null
      echo "| $cost | $seed | $(sweep_eval_stats "$work/e.json") |"
    done
  done
  echo
  echo "**The general explorer, fine-tuned** from \`deploy/policies/general_64/robot0.ckpt\` (the network shipped before 2026-12-22) for $steps env steps per arm"
  echo "(teams of 1 to 8, the general experiment's maps and seed), evaluated on the validation family"
  echo "(20 generated buildings, seeds 200000-200019), 3,000 steps and 200 m per robot. The control arm"
  echo "fine-tunes with the unchanged reward, so that the other arms are compared at the same training."
  echo
  echo "| arm | change | robots | success | path per robot (m) | exploration rate | walls | robots |"
  echo "|---|---|---|---|---|---|---|---|"
  base="$work/general.pbtxt"
  sweep_general_finetune > "$base"
  for n in 1 4; do
    "$M" eval --config "$base" --policy 0="$MAPLESS_ROOT/deploy/policies/general_64/robot0.ckpt" --map "$V" --robots "$n" \
      --episodes "$episodes" --greedy --json "$work/e.json" > /dev/null
    echo "| general_64, before 2026-12-22 (not fine-tuned) | - | $n | $(sweep_eval_stats "$work/e.json") |"
    "$M" eval --config "$base" --map "$V" --robots "$n" --episodes "$episodes" --baseline frontier --json "$work/e.json" > /dev/null
    echo "| frontier (Yamauchi) | - | $n | $(sweep_eval_stats "$work/e.json") |"
  done
  # name|line after which to add (~line: in whose place)|added lines (|-separated): sweep_arm
  for arm in "control|old_position: -5|" "distance|old_position: -5|distance_per_m: -2.5" \
             "overlap|old_position: -5|teammate_position: -3" "centralised critic|share_policy: true|centralized_critic: true"; do
    sweep_arm "$base" "$arm" "$work/arm.pbtxt"
    echo "  general, $name" >&2
    "$M" train --config "$work/arm.pbtxt" --steps "$steps" --out "$work/arm" --json "$work/t.json" > "$work/train.log"
    for n in 1 4; do
      "$M" eval --config "$work/arm.pbtxt" --policy 0="$work/arm/robot0.ckpt" --map "$V" --robots "$n" \
        --episodes "$episodes" --greedy --json "$work/e.json" > /dev/null
      echo "| $name | $change | $n | $(sweep_eval_stats "$work/e.json") |"
    done
  done
} > "$out.tmp"
sweep_publish reward-shaping "$out"
