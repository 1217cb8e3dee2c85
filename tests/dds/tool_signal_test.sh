#!/usr/bin/env bash
# SIGTERM to the tools that start processes of their own (`mapless bench dds`, `mapless launch`)
# mid-run: each exits 130 saying it was stopped by a signal, and no simulator or agent it started
# is left running.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
export MAPLESS_DOMAIN="$domain"

# Starts `$@` in the background, waits until it has at least 3 children that have run 1 s, sends
# it SIGTERM, and checks its exit code, its message and that every child it had is gone.
stop_mid_run() {
  local name="$1"
  shift
  "$@" > "$work/$name.out" 2> "$work/$name.err" & local tool=$!
  pids+=("$tool")
  local kids=""
  for _ in $(seq 200); do
    kids="$(pgrep -P "$tool" | tr '\n' ' ' || true)"
    [ "$(echo "$kids" | wc -w)" -ge 3 ] && break
    sleep 0.05
  done
  [ "$(echo "$kids" | wc -w)" -ge 3 ] || { echo "$name: its processes did not start"; tail -n 5 "$work/$name.err"; exit 1; }
  sleep 1
  kids="$(pgrep -P "$tool" | tr '\n' ' ' || true)"
  kill -TERM "$tool"
  local rc=0
  wait "$tool" || rc=$?
  [ "$rc" = 130 ] || { echo "$name: exit $rc after SIGTERM, expected 130"; tail -n 5 "$work/$name.err"; exit 1; }
  grep -q "stopped by a signal" "$work/$name.err" || { echo "$name: no word of the signal"; tail -n 5 "$work/$name.err"; exit 1; }
  local k
  for k in $kids; do
    if kill -0 "$k" 2>/dev/null; then
      echo "$name: its process $k ($(cat "/proc/$k/comm" 2>/dev/null)) still runs"
      exit 1
    fi
  done
  echo "$name: $(echo "$kids" | wc -w) processes stopped with it"
}

stop_mid_run bench "$bin/mapless" bench dds --config "$src/tests/data/eight_robots.pbtxt" --agents 2 \
  --ticks 100000000 --profiles udp_loopback --one-robot-policy "$src/deploy/policies/reference/robot0.ckpt" \
  --out "$work/bench"
stop_mid_run launch "$bin/mapless" launch --config "$src/deploy/experiments/reference_2robots.pbtxt" \
  --episodes 1000000 --out "$work/launch"
echo "tool signals: bench dds and launch stopped with their processes"
