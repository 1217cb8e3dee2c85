#!/usr/bin/env bash
# Faults: an agent killed mid-episode leaves the simulator running (that robot stays put at each
# deadline, and the misses are reported); the same agent restarted rejoins and acts again.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
cfg="$src/tests/data/parity_2robots_loss25.pbtxt"
common=(--config "$cfg" --domain "$domain")
"$bin/mapless-agent" "${common[@]}" --robot-id 0 --verbose > "$work/a0.log" 2>&1 & pids+=($!)
"$bin/mapless-agent" "${common[@]}" --robot-id 1 --verbose > "$work/a1.log" 2>&1 & a1=$!; pids+=($a1)
"$bin/mapless-sim" "${common[@]}" --episodes 200 --deadline-ms 100 > "$work/sim.log" 2>&1 & sim=$!; pids+=($sim)
# Let the first episode run, then kill agent 1 without warning.
for _ in $(seq 200); do grep -q "episode 0 " "$work/sim.log" && break; sleep 0.05; done
kill -9 "$a1"
wait "$a1" 2>/dev/null || true
# The simulator goes on: robot 1 misses its deadlines, which the episode summaries report. The
# episode may last its 1,000 steps with robot 1 standing still (up to 60 s here under load).
for _ in $(seq 1200); do grep -E "episode [0-9]+ .*[1-9][0-9]* missed deadlines" "$work/sim.log" > /dev/null && break; sleep 0.05; done
kill -0 "$sim" || { echo "the simulator died with the agent"; cat "$work/sim.log"; exit 1; }
grep -E "[1-9][0-9]* missed deadlines" "$work/sim.log" > /dev/null || { echo "no missed deadline was reported"; cat "$work/sim.log"; exit 1; }
# Restart agent 1: it rejoins, and episodes end again with no missed deadline.
before=$(grep -c "mapless-sim: episode" "$work/sim.log")
"$bin/mapless-agent" "${common[@]}" --robot-id 1 --verbose > "$work/a1b.log" 2>&1 & pids+=($!)
rejoined=""
for _ in $(seq 600); do
  if tail -n +"$((before + 1))" "$work/sim.log" | grep -q ", 0 missed deadlines"; then rejoined=yes; break; fi
  kill -0 "$sim" || break
  sleep 0.05
done
[ -n "$rejoined" ] || { echo "the restarted agent did not rejoin:"; cat "$work/sim.log" "$work/a1b.log"; exit 1; }
# SIGTERM stops the simulator cleanly.
kill -TERM "$sim"
wait "$sim" || { echo "the simulator did not stop cleanly on SIGTERM"; exit 1; }
missed=$(grep -o "[0-9]* missed deadlines" "$work/sim.log" | awk '{s += $1} END {print s + 0}')
echo "faults: simulator survived the killed agent ($missed missed deadlines reported); the restarted agent rejoined"
