#!/usr/bin/env bash
# DDS lockstep benchmark: the simulator and N agent processes (the shipped listening policy on the
# reference map) for T ticks, on shared memory and on loopback UDP; prints ticks/s and the p50/p99
# tick latency the simulator measured (publish observations, wait for every action, step).
# Usage: deploy/bench-dds.sh [TICKS] [N...]   (default 3000 ticks, N = 1 2 4 8)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
"$MAPLESS_ROOT/deploy/install-deps.sh" >/dev/null
mapless_build >/dev/null
ticks="${1:-3000}"
shift || true
counts=("$@")
[ ${#counts[@]} -gt 0 ] || counts=(1 2 4 8)
bin="$MAPLESS_BUILD/bin"
work="$(mktemp -d)"
trap 'pkill -f "mapless-agent --config $work/" 2>/dev/null || true; rm -rf "$work"' EXIT
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1)"
for n in "${counts[@]}"; do
  cfg="$work/bench_$n.pbtxt"
  # The eight-robot test experiment cut down to n robots.
  awk -v n="$n" '/^robot \{/ { if (++k > n) next } { print }' "$MAPLESS_ROOT/tests/data/eight_robots.pbtxt" |
    sed -e "s|num_robots: 8|num_robots: $n|" -e "s|max_episode_steps: 60|max_episode_steps: 200|" \
        -e "s|\"\.\./\.\./|\"$MAPLESS_ROOT/|g" > "$cfg"
  # One robot has the one-robot state (108 inputs): it runs the one-robot policy.
  [ "$n" -eq 1 ] && sed -i "s|reference_2robots/robot1.ckpt|reference/robot0.ckpt|" "$cfg"
  for profile in shm udp_loopback; do
    domain=$((100 + RANDOM % 100))
    for r in $(seq 0 $((n - 1))); do
      "$bin/mapless-agent" --config "$cfg" --robot-id "$r" --domain "$domain" --profile "$profile" > /dev/null 2>&1 &
    done
    line=$("$bin/mapless-sim" --config "$cfg" --domain "$domain" --profile "$profile" --ticks "$ticks" --quiet 2>&1 | tail -1)
    pkill -f "mapless-agent --config $cfg" 2>/dev/null || true
    wait 2>/dev/null || true
    echo "$n agent(s), $profile: ${line#mapless-sim: }"
  done
done
