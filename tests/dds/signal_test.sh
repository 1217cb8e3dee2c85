#!/usr/bin/env bash
# SIGTERM / SIGINT: a simulator, two training agents and the trainer over shared memory, stopped
# by a signal mid-run, each exit 0 within 10 s, the trainer writes its checkpoints on the way out,
# and no shared-memory segment or lock of theirs is left in /dev/shm.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
shm_list() { ls /dev/shm 2>/dev/null | grep -E '^fast' | sort || true; }
shm_list > "$work/shm.before"
cfg="$src/tests/data/train_2robots_room.pbtxt"
common=(--config "$cfg" --domain "$domain" --profile shm)
"$bin/mapless-trainer" "${common[@]}" --envs 2 --steps 100000000 --out "$work/run" > "$work/trainer.log" 2>&1 & trainer=$!; pids+=($trainer)
"$bin/mapless-agent" "${common[@]}" --robot-id 0 --envs 2 --train > "$work/a0.log" 2>&1 & a0=$!; pids+=($a0)
"$bin/mapless-agent" "${common[@]}" --robot-id 1 --envs 2 --train > "$work/a1.log" 2>&1 & a1=$!; pids+=($a1)
"$bin/mapless-sim" "${common[@]}" --envs 2 > "$work/sim.log" 2>&1 & sim=$!; pids+=($sim)
# Running: the agents have made decisions and the trainer has updated at least once.
for _ in $(seq 600); do [ -s "$work/run/updates.csv" ] && [ "$(wc -l < "$work/run/updates.csv")" -ge 3 ] && break; sleep 0.05; done
[ "$(wc -l 2>/dev/null < "$work/run/updates.csv" || echo 0)" -ge 3 ] || { echo "training did not start"; tail -n 5 "$work"/*.log; exit 1; }
[ -n "$(shm_list | comm -13 "$work/shm.before" -)" ] || { echo "no shared-memory segment in use: is the shm profile in effect?"; exit 1; }
kill -TERM "$sim"
kill -INT "$a0"
kill -TERM "$a1"
kill -TERM "$trainer"
for name in sim a0 a1 trainer; do
  pid="${!name}"
  for _ in $(seq 200); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
  if kill -0 "$pid" 2>/dev/null; then echo "$name did not stop within 10 s of the signal"; tail -n 5 "$work/$name.log"; exit 1; fi
  rc=0; wait "$pid" || rc=$?
  [ "$rc" = 0 ] || { echo "$name exited with $rc after the signal:"; tail -n 10 "$work/$name.log"; exit 1; }
done
pids=()
[ -s "$work/run/robot0.ckpt" ] && [ -s "$work/run/robot1.ckpt" ] || { echo "the trainer wrote no checkpoint on the way out"; exit 1; }
left="$(shm_list | comm -13 "$work/shm.before" -)"
[ -z "$left" ] || { echo "shared memory left behind:"; echo "$left"; exit 1; }
echo "signals: 4 processes stopped cleanly (exit 0), checkpoints written, nothing left in /dev/shm"
