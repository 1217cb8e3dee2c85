#!/usr/bin/env bash
# Our processes built with ThreadSanitizer: the simulator and two agents run 3 episodes of the
# 2-robot policies with 25 % loss, over loopback UDP and over shared memory, then a short
# distributed training run (simulator, two training agents, trainer). Their samples are handled on
# Fast DDS's receive threads under the apps' mutexes, their deadlines on the run() threads (see
# README, "Threads"). Any report of a race, a deadlock or a misused mutex in our code fails the run
# (those inside Fast DDS are suppressed: it is not built with TSan here, tests/tsan_processes.supp).
# Run by deploy/sanitize.sh.
# Usage: tests/dds/tsan_processes_test.sh TSAN_BIN_DIR SOURCE_DIR
set -euo pipefail
default_domain="41"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
export TSAN_OPTIONS="halt_on_error=0 exitcode=66 suppressions=$src/tests/tsan_processes.supp log_path=$work/tsan"
export MAPLESS_PROFILES="$src/deploy/profiles"

# fail WHAT: prints the TSan reports (or the logs) and exits 1.
fail() {
  echo "$1"
  if ls "$work"/tsan.* > /dev/null 2>&1; then cat "$work"/tsan.*; else tail -n 20 "$work"/*.log; fi
  exit 1
}
# waited PID NAME: waits up to 30 s for a process to end; fails on a non-zero exit.
waited() {
  timeout 30 bash -c "while kill -0 $1 2>/dev/null; do sleep 0.1; done" || fail "$2 did not stop"
  local rc=0
  wait "$1" || rc=$?
  [ "$rc" = 0 ] || fail "$2 exited with $rc"
}

cfg="$src/tests/data/parity_2robots_loss25.pbtxt"
for profile in udp_loopback shm; do
  common=(--config "$cfg" --domain "$domain" --profile "$profile")
  # Over UDP, the viewer watches too (its DDS listeners, its loop, its WebSocket server and a
  # Foxglove client: four threads on shared state), and the simulator waits for it.
  sim_extra=()
  if [ "$profile" = udp_loopback ]; then
    "$bin/mapless-view" "${common[@]}" --port 0 --mcap "$work/view.mcap" > "$work/view.log" 2>&1 & v=$!; pids+=($v)
    sim_extra=(--observers 1 --tick-ms 5 --records "$work/records")
  fi
  "$bin/mapless-agent" "${common[@]}" --robot-id 0 > "$work/a0.log" 2>&1 & a0=$!; pids+=($a0)
  "$bin/mapless-agent" "${common[@]}" --robot-id 1 > "$work/a1.log" 2>&1 & a1=$!; pids+=($a1)
  if [ "$profile" = udp_loopback ]; then
    for _ in $(seq 300); do grep -q "open http://" "$work/view.log" && break; sleep 0.1; done
    url=$(grep -o "ws://[0-9.]*:[0-9]*" "$work/view.log" | head -1)
    [ -n "$url" ] || fail "the viewer printed no address"
    node "$src/tests/node/ws_check.js" "$url" "$work/records" 2 > "$work/ws.log" 2>&1 & w=$!; pids+=($w)
  fi
  timeout 300 "$bin/mapless-sim" "${common[@]}" --episodes 3 "${sim_extra[@]}" > "$work/sim.log" 2>&1 || fail "$profile: the simulator failed"
  waited "$a0" "$profile: agent 0"
  waited "$a1" "$profile: agent 1"
  if [ "$profile" = udp_loopback ]; then
    waited "$v" "the viewer"
    waited "$w" "the Foxglove client"
    grep "ws check" "$work/ws.log"
  fi
  pids=()
  ls "$work"/tsan.* > /dev/null 2>&1 && fail "$profile: ThreadSanitizer reports:"
  episodes=$(grep -c "mapless-sim: episode" "$work/sim.log" || true)
  [ "$episodes" = 3 ] || fail "$profile: expected 3 episodes, the simulator logged $episodes"
done

cfg="$src/tests/data/train_2robots_room.pbtxt"
common=(--config "$cfg" --domain "$domain")
"$bin/mapless-trainer" "${common[@]}" --steps 4096 --out "$work/train" > "$work/trainer.log" 2>&1 & trainer=$!; pids+=($trainer)
"$bin/mapless-agent" "${common[@]}" --robot-id 0 --train > "$work/a0.log" 2>&1 & pids+=($!)
"$bin/mapless-agent" "${common[@]}" --robot-id 1 --train > "$work/a1.log" 2>&1 & pids+=($!)
"$bin/mapless-sim" "${common[@]}" --quiet > "$work/sim.log" 2>&1 & pids+=($!)
timeout 300 bash -c "while kill -0 $trainer 2>/dev/null; do sleep 0.1; done" || fail "training did not finish"
wait "$trainer" || fail "the trainer failed"
grep -q "4096 env steps" "$work/trainer.log" || fail "training stopped short"
for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
pids=()
ls "$work"/tsan.* > /dev/null 2>&1 && fail "training: ThreadSanitizer reports:"
echo "tsan: simulator and 2 agents (UDP, with the viewer and a Foxglove client, and shared memory) and a training run with no ThreadSanitizer report"
