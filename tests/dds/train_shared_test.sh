#!/usr/bin/env bash
# Distributed training of one shared network (team.share_policy): a simulator, two agents and the
# trainer as processes over DDS. Both robots' returns rise, the trainer writes one checkpoint
# (robot0.ckpt), and that network then runs a team of three in one process.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
cfg="$src/tests/data/train_shared_room.pbtxt"
"$bin/mapless" launch --domain "$domain" --config "$cfg" --train --out "$work/run" > "$work/out.txt" 2> "$work/err.txt" || {
  echo "mapless launch --train failed:"; cat "$work/err.txt"; tail -n 20 "$work/run/"*.log; exit 1; }
cat "$work/out.txt"
for r in 0 1; do return_rose "$work/out.txt" "$r"; done
[ -s "$work/run/robot0.ckpt" ] || { echo "no checkpoint robot0.ckpt"; exit 1; }
[ ! -e "$work/run/robot1.ckpt" ] || { echo "a shared network wrote a second checkpoint"; exit 1; }
"$bin/mapless" eval --config "$cfg" --robots 3 --episodes 3 --policy 0="$work/run/robot0.ckpt" > "$work/eval.txt"
grep -q "3 robot(s), 3 episodes" "$work/eval.txt" || { cat "$work/eval.txt"; exit 1; }
echo "distributed shared training: both robots' returns rose; one checkpoint runs a team of three"
