#!/usr/bin/env bash
# Simulator killed mid-training (SIGKILL) and a new one started, with 4 environments per sample:
# the agents and the trainer are not restarted. Each agent notices the new simulator session in
# every environment and drops the transitions the old one will never give feedback for; training
# goes on to its total. No update is lost and no rollout counted twice: each robot's updates are
# 1, 2, ... once each, update n having trained exactly n x 4 envs x 64 steps, and the trainer used
# exactly one rollout per robot, environment and update. With "lag" as the third argument, the
# same with train.policy_lag 1.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
cfg="$src/tests/data/train_2robots_room.pbtxt"
with_policy_lag_if_asked "${3:-}"  # "lag": with train.policy_lag 1
envs=4
common=(--config "$cfg" --domain "$domain" --envs "$envs")
steps=40960  # 160 updates of 4 envs x 64 steps (updates.csv is written in bursts: the kill comes after one)
updates=$((steps / (envs * 64)))
"$bin/mapless-trainer" "${common[@]}" --steps "$steps" --out "$work/run" > "$work/trainer.log" 2>&1 & trainer=$!; pids+=($trainer)
"$bin/mapless-sim" "${common[@]}" --deadline-ms 500 --quiet > "$work/sim1.log" 2>&1 & sim=$!; pids+=($sim)
"$bin/mapless-agent" "${common[@]}" --robot-id 0 --train --verbose > "$work/a0.log" 2>&1 & a0=$!; pids+=($a0)
"$bin/mapless-agent" "${common[@]}" --robot-id 1 --train --verbose > "$work/a1.log" 2>&1 & a1=$!; pids+=($a1)
rows() { if [ -f "$work/run/updates.csv" ]; then wc -l < "$work/run/updates.csv"; else echo 0; fi; }
# Past update 10 (1 header line + 2 robots x 10 rows), well before the end.
for _ in $(seq 1200); do [ "$(rows)" -ge 21 ] && break; sleep 0.02; done
[ "$(rows)" -ge 21 ] || { echo "training did not reach update 10"; tail -n 5 "$work"/*.log; exit 1; }
kill -9 "$sim"
wait "$sim" 2>/dev/null || true
at_kill=$(( ($(rows) - 1) / 2 ))
"$bin/mapless-sim" "${common[@]}" --deadline-ms 500 --quiet > "$work/sim2.log" 2>&1 & sim=$!; pids+=($sim)
for _ in $(seq 2400); do kill -0 "$trainer" 2>/dev/null || break; sleep 0.05; done
kill -0 "$trainer" 2>/dev/null && { echo "training did not finish within 120 s of the restart"; tail -n 5 "$work"/*.log; exit 1; }
rc=0
wait "$trainer" || rc=$?
[ "$rc" = 0 ] || { echo "the trainer failed ($rc):"; cat "$work/trainer.log"; exit 1; }
kill -TERM "$sim" "$a0" "$a1"
for p in "$sim" "$a0" "$a1"; do wait "$p" 2>/dev/null || true; done
pids=()
grep -q "mapless-trainer: $steps env steps" "$work/trainer.log" || { echo "training did not reach its total:"; cat "$work/trainer.log"; exit 1; }
for r in 0 1; do
  n=$(grep -c "a new simulator session" "$work/a$r.log" || true)
  [ "$n" = "$envs" ] || { echo "agent $r noticed the new simulator in $n of $envs environments:"; cat "$work/a$r.log"; exit 1; }
done
acted_with_lag_if_asked "${3:-}" "$work/a0.log" "$work/a1.log"
# Every update once per robot, in order, each with exactly its share of env steps.
awk -F, -v envs="$envs" -v updates="$updates" '
  NR > 1 { n[$3]++; if ($1 != n[$3]) { print "robot " $3 ": update " $1 " where " n[$3] " was due"; bad = 1 }
           if ($2 != $1 * envs * 64) { print "update " $1 " of robot " $3 " trained " $2 " env steps, not " $1 * envs * 64; bad = 1 } }
  END { for (r = 0; r < 2; ++r) if (n[r] != updates) { print "robot " r ": " n[r] " updates, not " updates; bad = 1 }; exit bad }' \
  "$work/run/updates.csv" || { echo "updates lost, repeated or miscounted"; exit 1; }
used=$(sed -n 's/^mapless-trainer: [0-9]* rollouts received, \([0-9]*\) used.*/\1/p' "$work/trainer.log")
[ "$used" = $((updates * envs * 2)) ] || { echo "the trainer used $used rollouts, not $((updates * envs * 2)):"; cat "$work/trainer.log"; exit 1; }
echo "training through a simulator restart: killed after update $at_kill of $updates, all $updates updates once each, $used rollouts used, $envs environments per sample"
