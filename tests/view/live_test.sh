#!/usr/bin/env bash
# A live run watched by clients we did not write. Usage: live_test.sh BIN SRC MODE [OUT]
#   ws:   `mapless launch --view` watched by a Foxglove WebSocket client (@foxglove/ws-protocol):
#         the robot poses it receives match the simulator's records of those ticks;
#   page: the same run's page opened in headless Chromium: robots drawn, episode count rising;
#         the screenshot goes to OUT (default: the work folder);
#   mcap: `mapless launch --mcap` (the viewer records without serving): @mcap/core reads the file,
#         every tick matches the simulator's records, the links' figures the agents' logs;
#   bad:  clients that break the protocol, and one that stalls, against mapless-view: each bad one
#         is dropped with a log line, the stalled one's oldest messages are dropped and counted,
#         a well-behaved client keeps receiving.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../dds/lib.sh" "$@"
mode=$3
shot=${4:-$work/page.png}
experiment="$src/deploy/experiments/reference_2robots_both.pbtxt"
node_dir="$src/tests/node"

# Waits for a log line with the viewer's address; prints the ws:// or http:// URL.
wait_url() {  # LOG SCHEME
  for _ in $(seq 200); do
    if grep -q "open http://" "$1" 2>/dev/null; then
      if [ "$2" = ws ]; then grep -o "ws://[0-9.]*:[0-9]*" "$1" | head -1; else grep -o "http://[0-9.]*:[0-9]*/" "$1" | head -1; fi
      return 0
    fi
    sleep 0.1
  done
  echo "no viewer address in $1:" >&2
  cat "$1" >&2
  return 1
}

case "$mode" in
  ws | page)
    # A run longer than any client needs (a loaded machine may take seconds to start a browser);
    # stopped by a signal once the client is done, as a user stops it.
    "$bin/mapless" launch --config "$experiment" --domain "$domain" --episodes 1000 --view 0 --tick-ms 10 \
      --out "$work/run" >"$work/launch.out" 2>"$work/launch.err" &
    launch=$!
    pids+=("$launch")
    if [ "$mode" = ws ]; then
      node "$node_dir/ws_check.js" "$(wait_url "$work/launch.err" ws)" "$work/run/records" 2
    else
      node "$node_dir/page_check.js" "$(wait_url "$work/launch.err" http)" 2 "$shot"
    fi
    kill -INT "$launch"
    rc=0
    wait "$launch" || rc=$?
    [ "$rc" = 130 ] || { echo "mapless launch exited $rc on SIGINT, expected 130:"; cat "$work/launch.err"; exit 1; }
    grep -q "ticks and .* 0 episodes lost" "$work/run/view.log" || { echo "the viewer lost episodes:"; cat "$work/run/view.log"; exit 1; }
    grep "ticks and" "$work/run/view.log"
    ;;
  mcap)
    "$bin/mapless" launch --config "$src/tests/data/parity_2robots_loss25.pbtxt" --domain "$domain" --episodes 3 \
      --mcap "$work/run/run.mcap" --out "$work/run" >"$work/launch.out" 2>"$work/launch.err" ||
      { echo "mapless launch failed:"; cat "$work/launch.err"; exit 1; }
    test ! -e "$work/run/run.mcap.partial" || { echo "a .partial file was left behind"; exit 1; }
    node "$node_dir/mcap_check.js" "$work/run/run.mcap" "$work/run/records" "$work/run"
    ;;
  bad)
    "$bin/mapless-view" --config "$experiment" --domain "$domain" --port 0 --max-rate 1000 --client-queue 64 \
      >"$work/view.log" 2>&1 &
    pids+=($!)
    url=$(wait_url "$work/view.log" ws)
    for r in 0 1; do
      "$bin/mapless-agent" --config "$experiment" --domain "$domain" --robot-id "$r" >"$work/agent$r.log" 2>&1 &
      pids+=($!)
    done
    "$bin/mapless-sim" --config "$experiment" --domain "$domain" --episodes 100000 --observers 1 --tick-ms 1 --quiet \
      >"$work/sim.log" 2>&1 &
    pids+=($!)
    node "$node_dir/ws_bad_clients.js" "$url"
    n=$(grep -c "dropped: " "$work/view.log" || true)
    [ "$n" -ge 8 ] || { echo "the viewer logged $n dropped clients, expected 8:"; cat "$work/view.log"; exit 1; }
    echo "bad clients: the viewer logged $n dropped clients"
    ;;
  *)
    echo "live_test.sh: unknown mode $mode" >&2
    exit 2
    ;;
esac
