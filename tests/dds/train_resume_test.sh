#!/usr/bin/env bash
# Trainer killed mid-run (SIGKILL, no warning) and restarted with --resume: it loads its last
# checkpoints (written atomically, so never torn), publishes their weights under a new session,
# the running agents take them and drop what they had collected for the dead trainer, and
# training goes on to the total step count. Nothing is restarted but the trainer. With "lag" as
# the third argument, the same with train.policy_lag 1.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
cfg="$src/tests/data/train_2robots_room.pbtxt"
with_policy_lag_if_asked "${3:-}"  # "lag": with train.policy_lag 1
common=(--config "$cfg" --domain "$domain" --envs 2)
steps=20000  # 156 updates of 2 envs x 64 steps; checkpoints every 50
"$bin/mapless-trainer" "${common[@]}" --steps "$steps" --out "$work/run" > "$work/trainer1.log" 2>&1 & trainer=$!; pids+=($trainer)
"$bin/mapless-sim" "${common[@]}" --deadline-ms 500 --quiet > "$work/sim.log" 2>&1 & sim=$!; pids+=($sim)
"$bin/mapless-agent" "${common[@]}" --robot-id 0 --train --verbose > "$work/a0.log" 2>&1 & a0=$!; pids+=($a0)
"$bin/mapless-agent" "${common[@]}" --robot-id 1 --train --verbose > "$work/a1.log" 2>&1 & a1=$!; pids+=($a1)
# Past the first checkpoint (update 50: 1 header line + 2 robots x 50 rows), well before the end.
for _ in $(seq 1200); do [ "$(wc -l 2>/dev/null < "$work/run/updates.csv" || echo 0)" -ge 121 ] && break; sleep 0.05; done
[ "$(wc -l 2>/dev/null < "$work/run/updates.csv" || echo 0)" -ge 121 ] || { echo "training did not reach update 60"; tail -n 5 "$work"/*.log; exit 1; }
kill -9 "$trainer"
wait "$trainer" 2>/dev/null || true
"$bin/mapless-trainer" "${common[@]}" --steps "$steps" --out "$work/run" --resume > "$work/trainer2.log" 2>&1 & trainer=$!; pids+=($trainer)
rc=0
for _ in $(seq 2400); do kill -0 "$trainer" 2>/dev/null || break; sleep 0.05; done
kill -0 "$trainer" 2>/dev/null && { echo "the resumed trainer did not finish within 120 s"; tail -n 5 "$work"/*.log; exit 1; }
wait "$trainer" || rc=$?
[ "$rc" = 0 ] || { echo "the resumed trainer failed ($rc):"; cat "$work/trainer2.log"; exit 1; }
grep -E "resumed from update (50|100|150) " "$work/trainer2.log" || { echo "the trainer did not resume from a checkpoint:"; cat "$work/trainer2.log"; exit 1; }
grep -q "mapless-trainer: 19968 env steps" "$work/trainer2.log" || { echo "training did not reach its total:"; cat "$work/trainer2.log"; exit 1; }
kill -TERM "$sim" "$a0" "$a1"
for p in "$sim" "$a0" "$a1"; do wait "$p" 2>/dev/null || true; done
pids=()
for r in 0 1; do
  grep -q "a new trainer session" "$work/a$r.log" || { echo "agent $r never took the resumed trainer's weights:"; cat "$work/a$r.log"; exit 1; }
done
acted_with_lag_if_asked "${3:-}" "$work/a0.log" "$work/a1.log"
"$bin/mapless" eval --config "$cfg" --episodes 2 --policy 0="$work/run/robot0.ckpt" --policy 1="$work/run/robot1.ckpt" > /dev/null
echo "trainer resume: killed after update 60, resumed from its checkpoint, trained to 19968 env steps with the same agents"
