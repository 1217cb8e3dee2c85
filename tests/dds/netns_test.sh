#!/usr/bin/env bash
# Several hosts: the simulator and two agents, each in a network namespace of its own created by
# this test (veth pairs to a bridge in a fourth namespace), talk over UDP with the cross-host
# profile (deploy/profiles/udp_hosts.xml, initial peers) and finish their episodes. Skipped, with a
# message, where namespaces cannot be made. Nothing leaves the namespaces.
set -euo pipefail
bin="$1"
src="$2"
tag="ml$$"
tag="${tag:0:8}"
net="${tag}n"
hosts=("${tag}s" "${tag}a" "${tag}b")
addrs=(10.213.77.1 10.213.77.2 10.213.77.3)
work="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for h in "${hosts[@]}" "$net"; do ip netns del "$h" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
if ! ip netns add "$net" 2>/dev/null; then
  echo "SKIPPED: cannot create network namespaces here (needs root and ip netns)"; exit 0
fi
ip -n "$net" link add br0 type bridge
ip -n "$net" link set br0 up
for i in 0 1 2; do
  h="${hosts[$i]}"
  ip netns add "$h"
  ip link add "${tag}v$i" type veth peer name "${tag}p$i"
  ip link set "${tag}v$i" netns "$h"
  ip link set "${tag}p$i" netns "$net"
  ip -n "$net" link set "${tag}p$i" master br0 up
  ip -n "$h" addr add "${addrs[$i]}/24" dev "${tag}v$i"
  ip -n "$h" link set "${tag}v$i" up
  ip -n "$h" link set lo up
  peers=""
  for a in "${addrs[@]}"; do peers+="<locator><udpv4><address>$a</address></udpv4></locator>"; done
  sed -e "s|SELF_ADDRESS|${addrs[$i]}|g" -e "s|<!-- PEERS -->|$peers|" "$src/deploy/profiles/udp_hosts.xml" > "$work/host$i.xml"
done
cfg="$src/tests/data/parity_2robots_loss25.pbtxt"
run() { local i=$1; shift; ip netns exec "${hosts[$i]}" "$@" --config "$cfg" --profile "$work/host$i.xml:mapless_udp_hosts"; }
run 1 "$bin/mapless-agent" --robot-id 0 --verbose > "$work/a0.log" 2>&1 & pids+=($!)
run 2 "$bin/mapless-agent" --robot-id 1 --verbose > "$work/a1.log" 2>&1 & pids+=($!)
if ! timeout 120 ip netns exec "${hosts[0]}" "$bin/mapless-sim" --config "$cfg" --profile "$work/host0.xml:mapless_udp_hosts" \
    --episodes 3 --startup-timeout-ms 60000 > "$work/sim.log" 2>&1; then
  echo "the simulator failed:"; cat "$work/sim.log" "$work/a0.log" "$work/a1.log"; exit 1
fi
cat "$work/sim.log"
[ "$(grep -c "mapless-sim: episode" "$work/sim.log")" -eq 3 ] || { echo "expected 3 episodes"; exit 1; }
if grep "missed deadlines" "$work/sim.log" | grep -vq ", 0 missed deadlines"; then echo "deadlines were missed across hosts"; exit 1; fi
echo "several hosts: simulator and two agents in three network namespaces finished 3 episodes over UDP"
