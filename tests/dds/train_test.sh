#!/usr/bin/env bash
# Distributed training: a simulator, two agents and the trainer, as separate processes over DDS,
# make both robots' returns rise (first 50 episodes against the last 50) and leave checkpoints.
set -euo pipefail
bin="$1"
src="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$bin/mapless" launch ${MAPLESS_TEST_DOMAIN:+--domain "$MAPLESS_TEST_DOMAIN"} --config "$src/tests/data/train_2robots_room.pbtxt" --train --out "$work/run" > "$work/out.txt" 2> "$work/err.txt" || {
  echo "mapless launch --train failed:"; cat "$work/err.txt"; tail -n 20 "$work/run/"*.log; exit 1; }
cat "$work/out.txt"
for r in 0 1; do
  line=$(grep "robot $r: mean return" "$work/out.txt") || { echo "no return line for robot $r"; exit 1; }
  first=$(echo "$line" | sed -E 's/.*first 50 episodes (-?[0-9.]+).*/\1/')
  last=$(echo "$line" | sed -E 's/.*last 50 (-?[0-9.]+).*/\1/')
  awk -v f="$first" -v l="$last" 'BEGIN { exit !(l > f + 0.5) }' || { echo "robot $r: return did not rise ($first -> $last)"; exit 1; }
  [ -s "$work/run/robot$r.ckpt" ] || { echo "no checkpoint for robot $r"; exit 1; }
done
"$bin/mapless" eval --config "$src/tests/data/train_2robots_room.pbtxt" --episodes 3 \
  --policy 0="$work/run/robot0.ckpt" --policy 1="$work/run/robot1.ckpt" > /dev/null
echo "distributed training: both robots' returns rose; checkpoints evaluate"
