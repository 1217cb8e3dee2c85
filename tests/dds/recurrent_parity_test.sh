#!/usr/bin/env bash
# Parity of a recurrent actor: a team of two sharing one network with a GRU core under its actor
# (ppo.network.gru_hidden) and range sectors in its state (exploration.range_sectors), trained
# briefly in one process, then evaluated through `mapless launch` (a simulator and an agent per
# robot over DDS, 25 % loss in the communication module) and by `mapless eval` in one process: the
# same episodes, step for step. Each agent carries the core's state per environment and zeroes it
# when an episode starts, as the in-process evaluation (and training) does.
# With "points" as the fifth argument, the actor has a point encoder (ppo.network.point_features)
# instead of the core: each agent's decisions pool the points as the in-process ones do.
# usage: recurrent_parity_test.sh BIN SRC [EPISODES [ENVS [points]]]   (ENVS > 1: batched samples, greedy)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
episodes="${3:-4}"
network="network { hidden: 32 gru_hidden: 16 }"
[ "${5:-}" = points ] && network="network { hidden: 32 point_features: 8 }"
experiment() {  # experiment ROBOT_BLOCK
  cat <<PBTXT
name: "recurrent_parity"
map: "$src/simulator/maps/seed/reference.txt"
world {
  num_robots: 2
  exploration_radius_m: 2.0
  success_rate: 0.93
  max_episode_steps: 200
}
exploration {
  trajectory_points: 20
  mask_collision_moves: true
  range_sectors: 24
}
team { share_policy: true }
comm { bernoulli { p: 0.25 } }
ppo {
  rollout_steps: 64
  num_envs: 4
  $network
}
$1
seed: 9
PBTXT
}
experiment "" > "$work/train.pbtxt"
"$bin/mapless" train --config "$work/train.pbtxt" --steps 8192 --out "$work/run" > "$work/train.txt" 2>&1 || { cat "$work/train.txt"; exit 1; }
experiment "robot { policy: \"$work/run/robot0.ckpt\" }" > "$work/eval.pbtxt"
"$src/tests/dds/parity_test.sh" "$bin" "$src" "$episodes" "$work/eval.pbtxt" "${4:-1}"
