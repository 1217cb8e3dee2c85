#!/usr/bin/env bash
# Faults during training: an agent SIGKILLed mid-run and restarted gets the latest weights (the
# policy topic is transient-local) and training goes on to the end; the surviving agent drops the
# transitions the simulator never applied instead of waiting for their feedback forever. With "lag"
# as the third argument, the same with train.policy_lag 1.
set -euo pipefail
default_domain="$((120 + $$ % 30))"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
cfg="$src/tests/data/train_2robots_room.pbtxt"
# With policy lag the restarted agent joins a trainer that may hold the next round's rollouts.
with_policy_lag_if_asked "${3:-}"
common=(--config "$cfg" --domain "$domain" --envs 2)
# 625 updates of 2 envs x 64 steps: long enough, at several thousand env steps a second, for the
# agent to be killed and restarted well before the end.
"$bin/mapless-trainer" "${common[@]}" --steps 80000 --out "$work" > "$work/trainer.log" 2>&1 & trainer=$!; pids+=($trainer)
"$bin/mapless-sim" "${common[@]}" --deadline-ms 200 --quiet > "$work/sim.log" 2>&1 & pids+=($!)
"$bin/mapless-agent" "${common[@]}" --robot-id 0 --train --verbose > "$work/a0.log" 2>&1 & pids+=($!)
"$bin/mapless-agent" "${common[@]}" --robot-id 1 --train --verbose > "$work/a1.log" 2>&1 & a1=$!; pids+=($a1)
# Once updates are being made (updates.csv is written in bursts: its first rows), not after a time.
rows() { if [ -f "$work/updates.csv" ]; then wc -l < "$work/updates.csv"; else echo 0; fi; }
for _ in $(seq 1500); do [ "$(rows)" -ge 3 ] && break; sleep 0.02; done
[ "$(rows)" -ge 3 ] || { echo "training made no update"; tail -n 5 "$work"/*.log; exit 1; }
kill -0 "$trainer" 2>/dev/null || { echo "training ended before the agent could be killed"; exit 1; }
kill -9 "$a1"
wait "$a1" 2>/dev/null || true
sleep 0.5
kill -0 "$trainer" 2>/dev/null || { echo "training ended before the agent was restarted"; exit 1; }
"$bin/mapless-agent" "${common[@]}" --robot-id 1 --train --verbose > "$work/a1b.log" 2>&1 & pids+=($!)
if ! timeout 300 bash -c "while kill -0 $trainer 2>/dev/null; do sleep 0.1; done"; then echo "training did not finish"; cat "$work/trainer.log"; exit 1; fi
wait "$trainer" || { echo "the trainer failed:"; cat "$work/trainer.log"; exit 1; }
cat "$work/trainer.log" | tail -3
grep -q "80000 env steps" "$work/trainer.log" || { echo "training stopped short"; exit 1; }
for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
sleep 1
cat "$work/a0.log" "$work/a1b.log" | grep decisions || true
version=$(sed -nE 's/.*policy version ([0-9]+).*/\1/p' "$work/a1b.log" | tail -1)
[ "${version:-0}" -gt 1 ] || { echo "the restarted agent did not get new weights"; cat "$work/a1b.log"; exit 1; }
acted_with_lag_if_asked "${3:-}" "$work/a0.log" "$work/a1b.log"
echo "training faults: the restarted agent got the latest weights (version $version) and training finished"
