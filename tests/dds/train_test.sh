#!/usr/bin/env bash
# Distributed training: a simulator, two agents and the trainer, as separate processes over DDS,
# make both robots' returns rise (first 50 episodes against the last 50) and leave checkpoints.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
"$bin/mapless" launch --domain "$domain" --config "$src/tests/data/train_2robots_room.pbtxt" --train --out "$work/run" --json "$work/train.json" > "$work/out.txt" 2> "$work/err.txt" || {
  echo "mapless launch --train failed:"; cat "$work/err.txt"; tail -n 20 "$work/run/"*.log; exit 1; }
cat "$work/out.txt"
for r in 0 1; do
  return_rose "$work/out.txt" "$r"
  [ -s "$work/run/robot$r.ckpt" ] || { echo "no checkpoint for robot $r"; exit 1; }
done
# Rollouts end to end: every rollout the agents sent was received, but for at most one per env and
# robot sent after the trainer's last update (2 robots x 2 envs here); repeats are counted apart.
sent=0; again=0
for r in 0 1; do
  line=$(grep "mapless-agent $r: .* rollouts sent" "$work/run/agent$r.log") || { echo "agent $r reports no rollouts"; exit 1; }
  sent=$((sent + $(echo "$line" | sed -E 's/.* ([0-9]+) rollouts sent.*/\1/')))
  again=$((again + $(echo "$line" | sed -E 's/.* ([0-9]+) sent again.*/\1/')))
done
received=$(sed -nE 's/^mapless-trainer: ([0-9]+) rollouts received.*/\1/p' "$work/out.txt" "$work/run/trainer.log" | head -n 1)
[ -n "$received" ] || { echo "the trainer reports no rollouts received"; exit 1; }
if [ "$received" -gt $((sent + again)) ] || [ $((sent - received)) -gt 4 ]; then
  echo "rollouts: $sent sent ($again again), $received received: some were lost"; exit 1
fi
echo "rollouts: $sent sent ($again again), $received received"
# The trainer's JSON summary: what it printed, and its time split into collecting and updating.
node -e '
  const j = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
  const ok = j.experiment === "train_2robots_room" && j.env_steps === Number(process.argv[2]) && j.envs === 2 &&
    j.wall_s > 0 && Math.abs(j.collecting_s + j.updating_s - j.wall_s) < 1e-6 && Math.abs(j.env_steps_per_s * j.wall_s - j.env_steps) < 1e-3;
  if (!ok) { console.error("trainer JSON: " + JSON.stringify(j)); process.exit(1); }' \
  "$work/train.json" "$(sed -nE 's/^mapless-trainer: ([0-9]+) env steps;.*/\1/p' "$work/out.txt" "$work/run/trainer.log" | head -n 1)" ||
  { echo "the trainer's JSON does not say what it printed"; exit 1; }
"$bin/mapless" eval --config "$src/tests/data/train_2robots_room.pbtxt" --episodes 3 \
  --policy 0="$work/run/robot0.ckpt" --policy 1="$work/run/robot1.ckpt" > /dev/null
echo "distributed training: both robots' returns rose; checkpoints evaluate"
