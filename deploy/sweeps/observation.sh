#!/usr/bin/env bash
# What the general explorer observes and remembers, measured as an ablation: the general explorer
# fine-tuned from its shipped network for the same number of env steps with its own state and
# network (the control), with range sectors appended to the state (exploration.range_sectors: the
# nearest return of each of N sectors of the scan over 3.5 m), and with a recurrent core under its
# actor (ppo.network.gru_hidden: a GRU whose state the actor reads beside the robot's state), and
# with the 7 nearest teammates' last heard positions in the state (exploration.teammate_positions),
# and with each path kept by MERGE_LAST instead of DROP_RANDOM (the newest positions as they are,
# the start, and the older path merged pairwise: a memory of the whole path at a coarser grain), and
# with a point encoder (ppo.network.point_features: features pooled from the trajectory points,
# whatever their order, read after the state), and with macro moves (exploration.move_cells: each
# decision moves up to 2 or 3 cells, so that gamma reaches further in cells). The
# shipped network widens to the new inputs with zero weights, so every arm starts from the same
# policy. Evaluated on the validation family of generated buildings (never a test map), teams of 1
# and 4, beside frontier.
# Writes docs/results/observation.md and docs/experiments.md's section between the observation
# markers.
# Usage: deploy/sweeps/observation.sh [EPISODES [FINE_TUNE_STEPS]]   (default 50, 10000000)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin observation 50 "${1:-}"
steps="${2:-10000000}"
V="$MAPS/generated/validation"

{
  echo "Measured by \`deploy/sweeps/observation.sh $episodes $steps\` on $(sweep_machine); $episodes episodes per row, greedy."
  echo
  echo "The general explorer fine-tuned from \`deploy/policies/general_64/robot0.ckpt\` (the network shipped before 2026-12-22) for $steps env steps per arm"
  echo "(teams of 1 to 8, the general experiment's maps and seed), evaluated on the validation family"
  echo "(20 generated buildings, seeds 200000-200019), 3,000 steps and 200 m per robot. The control arm"
  echo "fine-tunes with the unchanged state and network, so that the other arms are compared at the same training."
  echo
  echo "| arm | change | actor inputs | training (min) | robots | success | path per robot (m) | exploration rate | walls | robots |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  base="$work/general.pbtxt"
  sweep_general_finetune > "$base"
  for n in 1 4; do
    "$M" eval --config "$base" --map "$V" --robots "$n" --episodes "$episodes" --baseline frontier --json "$work/e.json" > /dev/null
    echo "| frontier (Yamauchi) | - | - | - | $n | $(sweep_eval_stats "$work/e.json") |"
  done
  # name|line after which to add (~line: in whose place)|added lines (|-separated): sweep_arm
  for arm in "control|num_envs: 16|" "24 sectors|mask_teammate_moves: true|range_sectors: 24" \
             "72 sectors|mask_teammate_moves: true|range_sectors: 72" "GRU core of 32|num_envs: 16|network { gru_hidden: 32 }" \
             "teammates' positions|mask_teammate_moves: true|teammate_positions: 7" \
             "merge-last memory|~trajectory_method: DROP_RANDOM|trajectory_method: MERGE_LAST" \
             "point encoder of 16|num_envs: 16|network { point_features: 16 }" \
             "macro moves of 2 cells|mask_teammate_moves: true|move_cells: 2" \
             "macro moves of 3 cells|mask_teammate_moves: true|move_cells: 3"; do
    sweep_arm "$base" "$arm" "$work/arm.pbtxt"
    echo "  general, $name" >&2
    t0=$SECONDS
    "$M" train --config "$work/arm.pbtxt" --steps "$steps" --out "$work/arm" --json "$work/t.json" > "$work/train.log"
    minutes=$(awk -v s=$((SECONDS - t0)) 'BEGIN { printf "%.1f", s / 60 }')
    protoc --decode=mapless.checkpoint.Checkpoint -I"$MAPLESS_ROOT/idl" "$MAPLESS_ROOT/idl/mapless_checkpoint.proto" \
      < "$work/arm/robot0.ckpt" > "$work/ckpt.txt"
    inputs=$(awk '$0 == "actor {" { inside = 1; next } inside && /sizes:/ && !done { print $2; done = 1 }' "$work/ckpt.txt")
    for n in 1 4; do
      "$M" eval --config "$work/arm.pbtxt" --policy 0="$work/arm/robot0.ckpt" --map "$V" --robots "$n" \
        --episodes "$episodes" --greedy --json "$work/e.json" > /dev/null
      echo "| $name | $change | ${inputs:-?} | $minutes | $n | $(sweep_eval_stats "$work/e.json") |"
    done
  done
} > "$out.tmp"
sweep_publish observation "$out"
