#!/usr/bin/env bash
# Distributed training of one shared network (team.share_policy): a simulator, two agents and the
# trainer as processes over DDS. Both robots' returns rise, the trainer writes one checkpoint
# (robot0.ckpt), and that network then runs a team of three in one process. With "central" as the
# third argument, with a centralised critic (team.centralized_critic): the simulator's team state
# reaches the trainer through the agents' rollouts, and the checkpoint's critic takes the state
# and kTeamStateFeatures (5) more inputs while its actor takes the state alone (read by protoc).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
cfg="$src/tests/data/train_shared_room.pbtxt"
if [ "${3:-}" = central ]; then
  sed -e 's|^team { share_policy: true }|team { share_policy: true centralized_critic: true }|' \
    -e 's|"\.\./\.\./|"'"$src"'/|' "$cfg" > "$work/central.pbtxt"
  grep -q "centralized_critic: true" "$work/central.pbtxt" || { echo "no centralised critic in the experiment"; exit 1; }
  cfg="$work/central.pbtxt"
fi
"$bin/mapless" launch --domain "$domain" --config "$cfg" --train --out "$work/run" > "$work/out.txt" 2> "$work/err.txt" || {
  echo "mapless launch --train failed:"; cat "$work/err.txt"; tail -n 20 "$work/run/"*.log; exit 1; }
cat "$work/out.txt"
for r in 0 1; do return_rose "$work/out.txt" "$r"; done
[ -s "$work/run/robot0.ckpt" ] || { echo "no checkpoint robot0.ckpt"; exit 1; }
[ ! -e "$work/run/robot1.ckpt" ] || { echo "a shared network wrote a second checkpoint"; exit 1; }
"$bin/mapless" eval --config "$cfg" --robots 3 --episodes 3 --policy 0="$work/run/robot0.ckpt" > "$work/eval.txt"
grep -q "3 robot(s), 3 episodes" "$work/eval.txt" || { cat "$work/eval.txt"; exit 1; }
if [ "${3:-}" = central ]; then
  protoc --decode=mapless.checkpoint.Checkpoint -I"$src/idl" "$src/idl/mapless_checkpoint.proto" < "$work/run/robot0.ckpt" \
    > "$work/ckpt.txt"
  inputs() { awk -v net="$1" '$0 == net " {" { inside = 1; next } inside && /sizes:/ { print $2; exit }' "$work/ckpt.txt"; }
  actor=$(inputs actor) critic=$(inputs critic)
  [ -n "$actor" ] && [ "$critic" = $((actor + 5)) ] || { echo "actor $actor inputs, critic $critic: expected actor + 5"; exit 1; }
  echo "distributed centralised critic: the critic takes $critic inputs, the actor $actor"
fi
echo "distributed shared training: both robots' returns rose; one checkpoint runs a team of three"
