#!/usr/bin/env bash
# DDS lockstep benchmark: `mapless bench dds` with the eight-robot test experiment (every robot the
# shipped listening policy on the reference map; the one-robot policy when alone), 200-step
# episodes, on shared memory and on loopback UDP. Prints a table of ticks/s, the p50/p99 tick
# latency the simulator measured (publish observations, wait for every action, step), the cores the
# processes kept busy and their CPU time per tick, and after each run the same pattern with Fast DDS
# alone (tests/bench/dds_pattern.cpp: no mapless code on the path) and mapless's share of it; JSON in
# build/bench/dds.json, logs in build/bench/dds/.
# Then 2 and 8 agents with 16 and 32 environments per sample (ENVS_TICKS ticks, default 3000; JSON
# in build/bench/dds_envs.json; ENVS=0 skips it). And the bytes a robot sends a tick with the
# memory of what was seen: the hand-made explorer, 4 robots in the office (MEMORY_TICKS ticks,
# default 6000; JSON in build/bench/dds_memory.json; MEMORY=0 skips it).
# Usage: deploy/bench-dds.sh [TICKS] [N...]   (default 30000 ticks, N = 1 2 4 8)
# 30,000 ticks, not fewer: Fast DDS alone runs its first few thousand ticks of one agent at 2.5 to 4
# times its steady rate (measured at 3,000 ticks: 25,476 ticks/s; at 30,000: 10,102; at 100,000:
# 10,423), where mapless's rate does not change with the length, so a short run understates
# mapless's share.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
"$MAPLESS_ROOT/deploy/install-deps.sh" >/dev/null
mapless_build >/dev/null
ticks="${1:-30000}"
shift || true
counts=("$@")
[ ${#counts[@]} -gt 0 ] || counts=(1 2 4 8)
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1)"
mkdir -p "$MAPLESS_BUILD/bench"
"$MAPLESS_BUILD/bin/mapless" bench dds --config "$MAPLESS_ROOT/tests/data/eight_robots.pbtxt" \
  --agents "$(IFS=,; echo "${counts[*]}")" --ticks "$ticks" --episode-steps 200 \
  --one-robot-policy "$MAPLESS_ROOT/deploy/policies/reference/robot0.ckpt" \
  --out "$MAPLESS_BUILD/bench/dds" --json "$MAPLESS_BUILD/bench/dds.json" --raw
# Many environments per sample: 2 and 8 agents with 16 and 32 environments, on shared memory.
# The hand-made explorer's trajectories carry its memory of what was seen (24 sectors, 48
# viewpoints a message, 32 openings): four robots in the 100 x 60 office, where the memory fills.
if [ "${MEMORY:-1}" != 0 ]; then
  "$MAPLESS_BUILD/bin/mapless" bench dds --config "$MAPLESS_ROOT/deploy/experiments/office_4robots.pbtxt" \
    --agents 4 --baseline openings --profiles shm,udp_loopback --ticks "${MEMORY_TICKS:-6000}" \
    --out "$MAPLESS_BUILD/bench/dds_memory" --json "$MAPLESS_BUILD/bench/dds_memory.json"
fi
if [ "${ENVS:-1}" != 0 ]; then
  "$MAPLESS_BUILD/bin/mapless" bench dds --config "$MAPLESS_ROOT/tests/data/eight_robots.pbtxt" \
    --agents 2,8 --envs 16,32 --profiles shm --ticks "${ENVS_TICKS:-3000}" --episode-steps 200 \
    --out "$MAPLESS_BUILD/bench/dds_envs" --json "$MAPLESS_BUILD/bench/dds_envs.json" --raw
fi
