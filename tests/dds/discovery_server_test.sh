#!/usr/bin/env bash
# The discovery-server profile: the simulator is the server, the agents its clients; they find
# each other through it (the agents exchange trajectories) and finish their episodes.
set -euo pipefail
default_domain="$((190 + $$ % 10))"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
profile="$src/deploy/profiles/discovery_server.xml"
cfg="$src/tests/data/parity_2robots_loss25.pbtxt"
for r in 0 1; do
  "$bin/mapless-agent" --config "$cfg" --domain "$domain" --robot-id $r --profile "$profile:mapless_ds_client" --verbose > "$work/a$r.log" 2>&1 &
  pids+=($!)
done
timeout 120 "$bin/mapless-sim" --config "$cfg" --domain "$domain" --profile "$profile:mapless_ds_server" --episodes 3 > "$work/sim.log" 2>&1 || {
  echo "the simulator failed:"; cat "$work/sim.log"; exit 1; }
cat "$work/sim.log"
[ "$(grep -c "mapless-sim: episode" "$work/sim.log")" -eq 3 ] || { echo "expected 3 episodes"; exit 1; }
for _ in $(seq 100); do grep -q "link" "$work/a0.log" && break; sleep 0.05; done
grep "link 1->0" "$work/a0.log"
arrived=$(sed -nE 's/.*link 1->0: ([0-9]+) sent, ([0-9]+) arrived.*/\2/p' "$work/a0.log")
[ "${arrived:-0}" -gt 0 ] || { echo "the agents did not hear each other through the server"; exit 1; }
echo "discovery server: 3 episodes, the agents exchanged $arrived trajectories"
