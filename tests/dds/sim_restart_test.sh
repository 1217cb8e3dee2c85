#!/usr/bin/env bash
# Simulator restarted: the simulator is killed (SIGKILL) mid-run and a new one started; the agents,
# not restarted, notice the new simulator session, forget the old episodes, and serve the new
# simulator's episodes to the end, after which they exit 0 like after any last episode.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
cfg="$src/tests/data/parity_2robots_loss25.pbtxt"
common=(--config "$cfg" --domain "$domain")
"$bin/mapless-agent" "${common[@]}" --robot-id 0 --verbose > "$work/a0.log" 2>&1 & a0=$!; pids+=($a0)
"$bin/mapless-agent" "${common[@]}" --robot-id 1 --verbose > "$work/a1.log" 2>&1 & a1=$!; pids+=($a1)
"$bin/mapless-sim" "${common[@]}" --episodes 100000 --deadline-ms 200 > "$work/sim1.log" 2>&1 & sim=$!; pids+=($sim)
for _ in $(seq 600); do [ "$(grep -c "mapless-sim: episode" "$work/sim1.log" || true)" -ge 3 ] && break; sleep 0.05; done
[ "$(grep -c "mapless-sim: episode" "$work/sim1.log" || true)" -ge 3 ] || { echo "the first simulator did not run"; tail -n 5 "$work"/*.log; exit 1; }
kill -9 "$sim"
wait "$sim" 2>/dev/null || true
sleep 0.5
"$bin/mapless-sim" "${common[@]}" --episodes 4 --deadline-ms 200 > "$work/sim2.log" 2>&1 & sim=$!; pids+=($sim)
for p in "$sim" "$a0" "$a1"; do
  for _ in $(seq 1200); do kill -0 "$p" 2>/dev/null || break; sleep 0.05; done
  kill -0 "$p" 2>/dev/null && { echo "process $p still running 60 s after the restart:"; tail -n 5 "$work"/*.log; exit 1; }
  wait "$p" || { echo "process $p failed:"; tail -n 5 "$work"/*.log; exit 1; }
done
pids=()
[ "$(grep -c "mapless-sim: episode" "$work/sim2.log")" = 4 ] || { echo "the new simulator did not finish its 4 episodes"; cat "$work/sim2.log"; exit 1; }
for r in 0 1; do grep -q "a new simulator session" "$work/a$r.log" || { echo "agent $r did not notice the new simulator"; cat "$work/a$r.log"; exit 1; }; done
# After the first episode of the new simulator, every robot answers every tick.
if tail -n +2 <(grep "mapless-sim: episode" "$work/sim2.log") | grep -v ", 0 missed deadlines"; then
  echo "robots missed deadlines after the restart:"; cat "$work/sim2.log"; exit 1
fi
echo "simulator restart: the agents followed the new simulator through its 4 episodes without a restart of their own"
