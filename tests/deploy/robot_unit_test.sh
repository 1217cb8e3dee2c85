#!/usr/bin/env bash
# The robot deploy assets as a user installs them (deploy/robot/): the systemd unit passes
# `systemd-analyze verify` with no complaint, and the agent started by the unit's own ExecStart
# line, with the environment file's settings and the unit's stack limit, on a "board" (a network
# namespace this test creates, with the experiment file but no map) plays 3 episodes against a
# simulator on a "base station" namespace over the robot-network profile (deploy/profiles/udp_hosts.xml).
# Nothing leaves the two namespaces.
set -euo pipefail
bin="$1"
src="$2"
work="$(mktemp -d)"
tag="mr$$"
tag="${tag:0:8}"
board="${tag}b"
base="${tag}s"
domain="${MAPLESS_TEST_DOMAIN:-42}"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  ip netns del "$board" 2>/dev/null || true
  ip netns del "$base" 2>/dev/null || true
  [ -n "${KEEP:-}" ] || rm -rf "$work"
}
trap cleanup EXIT
unit="$src/deploy/robot/mapless-agent@.service"

# 1. The unit file, with this build's paths, as systemd reads it.
if command -v systemd-analyze > /dev/null; then
  sed -e "s|/usr/local/bin/mapless-agent|$bin/mapless-agent|" -e "s|/etc/mapless/agent-%i.env|$work/etc/agent-%i.env|" \
    "$unit" > "$work/mapless-agent@.service"
  ln -s "$work/mapless-agent@.service" "$work/mapless-agent@0.service"
  mkdir -p "$work/etc" && touch "$work/etc/agent-0.env"
  if ! systemd-analyze verify "$work/mapless-agent@0.service" > "$work/verify.log" 2>&1 || [ -s "$work/verify.log" ]; then
    echo "systemd-analyze verify complained about $unit:"; cat "$work/verify.log"; exit 1
  fi
  verified="systemd-analyze verify passed"
else
  verified="systemd-analyze not here, unit not verified"
fi

# 2. A board and a base station.
if ! ip netns add "$board" 2>/dev/null; then
  echo "SKIPPED: cannot create network namespaces here (needs root and ip netns); $verified"; exit 0
fi
ip netns add "$base"
ip link add "${tag}v0" type veth peer name "${tag}v1"
ip link set "${tag}v0" netns "$board"
ip link set "${tag}v1" netns "$base"
addr_board=10.214.33.2
addr_base=10.214.33.1
ip -n "$board" addr add "$addr_board/24" dev "${tag}v0"
ip -n "$base" addr add "$addr_base/24" dev "${tag}v1"
for ns in "$board" "$base"; do ip -n "$ns" link set lo up; done
ip -n "$board" link set "${tag}v0" up
ip -n "$base" link set "${tag}v1" up
peers="<locator><udpv4><address>$addr_board</address></udpv4></locator><locator><udpv4><address>$addr_base</address></udpv4></locator>"
mkdir -p "$work/etc"
for h in board base; do
  a="addr_$h"
  sed -e "s|SELF_ADDRESS|${!a}|g" -e "s|<!-- PEERS -->|$peers|" "$src/deploy/profiles/udp_hosts.xml" > "$work/etc/$h.xml"
done

# 3. The board's files: the experiment alone (its map stays on the base station) and the policy.
cp "$src/deploy/experiments/reference.pbtxt" "$work/etc/experiment.pbtxt"
cp "$src/deploy/policies/reference/robot0.ckpt" "$work/etc/robot.ckpt"
sed -e "s|^MAPLESS_CONFIG=.*|MAPLESS_CONFIG=$work/etc/experiment.pbtxt|" \
    -e "s|^MAPLESS_POLICY=.*|MAPLESS_POLICY=$work/etc/robot.ckpt|" \
    -e "s|^MAPLESS_DOMAIN=.*|MAPLESS_DOMAIN=$domain|" \
    -e "s|^MAPLESS_PROFILE=.*|MAPLESS_PROFILE=$work/etc/board.xml:mapless_udp_hosts|" \
    "$src/deploy/robot/agent.env" > "$work/etc/agent-0.env"

# 4. The agent as the unit starts it: its ExecStart line, %i = 0, its Environment= lines, the
# environment file, LimitSTACK.
exec_start="$(sed -n 's/^ExecStart=//p' "$unit")"
exec_start="${exec_start//%i/0}"
exec_start="${exec_start//\/usr\/local\/bin\/mapless-agent/$bin/mapless-agent}"
stack_kib=$(( $(sed -n 's/^LimitSTACK=\([0-9]*\)M$/\1/p' "$unit") * 1024 ))
[ "$stack_kib" -gt 0 ] || { echo "no LimitSTACK=NM in $unit"; exit 1; }
(
  while IFS= read -r kv; do export "${kv?}"; done < <(sed -n 's/^Environment=//p' "$unit")
  set -a
  source "$work/etc/agent-0.env"
  set +a
  ulimit -s "$stack_kib"
  eval "exec ip netns exec $board $exec_start"
) > "$work/agent.log" 2>&1 &
agent=$!
pids+=($agent)
if ! timeout 120 ip netns exec "$base" "$bin/mapless-sim" --config "$src/deploy/experiments/reference.pbtxt" --domain "$domain" \
    --profile "$work/etc/base.xml:mapless_udp_hosts" --episodes 3 > "$work/sim.log" 2>&1; then
  echo "the simulator failed:"; cat "$work/sim.log" "$work/agent.log"; exit 1
fi
[ "$(grep -c "mapless-sim: episode" "$work/sim.log")" -eq 3 ] || { echo "expected 3 episodes:"; cat "$work/sim.log"; exit 1; }
if grep "missed deadlines" "$work/sim.log" | grep -vq ", 0 missed deadlines"; then
  echo "the board's agent missed deadlines:"; cat "$work/sim.log"; exit 1
fi
# The agent leaves by itself at the end of the run (systemd starts it again for the next one).
for _ in $(seq 100); do kill -0 "$agent" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$agent" 2>/dev/null; then echo "the agent did not leave after the last episode"; cat "$work/agent.log"; exit 1; fi
wait "$agent" || { echo "the agent exited non-zero:"; cat "$work/agent.log"; exit 1; }
grep -q "decision latency" "$work/agent.log" || { echo "no decision latency in the agent's log (--verbose from the env file)"; cat "$work/agent.log"; exit 1; }
echo "robot unit: $verified; the agent started by the unit's ExecStart and env file played 3 episodes from a board without the map"
