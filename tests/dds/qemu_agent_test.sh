#!/usr/bin/env bash
# An aarch64 agent (the cross build, under qemu-user) in a team with an x86 agent and the x86
# simulator, over UDP loopback with 25 % loss in the communication module: the episodes are the
# same, step for step, as `mapless eval` in one process. Also shows why the shim is there: this
# qemu-user refuses setsockopt(IP_MULTICAST_IF), which Fast DDS needs (tests/support/qemu_sockopt_shim.cpp).
# usage: qemu_agent_test.sh HOST_BIN SOURCE_DIR AARCH64_AGENT SHIM.so EMULATOR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
xagent="$3"
shim="$4"
emulator="$5"
episodes=3
cfg="$src/tests/data/parity_2robots_loss25.pbtxt"

# 1. The cause, as the emulator reports it (in a domain of its own, for a few seconds).
timeout 6 "$emulator" -strace "$xagent" --config "$cfg" --domain "$((domain + 1))" --robot-id 1 > "$work/strace.log" 2>&1 || true
if grep -a -q "setsockopt([0-9]*,0,32,.*errno=92" "$work/strace.log"; then
  echo "qemu: this qemu-user refuses setsockopt(IP_MULTICAST_IF) (errno 92): the agent runs with the shim"
elif grep -a -q "setsockopt([0-9]*,0,32,.*= 0" "$work/strace.log"; then
  echo "qemu: this qemu-user accepts setsockopt(IP_MULTICAST_IF): the shim changes nothing"
else
  echo "qemu: the agent under $emulator made no IP_MULTICAST_IF call:"; grep -a -E "socket|bind|setsockopt" "$work/strace.log" | head -20; exit 1
fi

# 2. The same episodes in one process, and with an emulated aarch64 agent over DDS.
"$bin/mapless" eval --config "$cfg" --episodes "$episodes" --records "$work/eval" > "$work/eval.txt"
common=(--config "$cfg" --domain "$domain")
"$bin/mapless-agent" "${common[@]}" --robot-id 0 > "$work/a0.log" 2>&1 & pids+=($!)
"$emulator" -E "LD_PRELOAD=$shim" "$xagent" "${common[@]}" --robot-id 1 --verbose > "$work/a1.log" 2>&1 & pids+=($!)
# A generous deadline: the emulated agent is slower, and a missed deadline would change the episode.
if ! timeout 240 "$bin/mapless-sim" "${common[@]}" --episodes "$episodes" --deadline-ms 2000 --records "$work/dds" > "$work/sim.log" 2>&1; then
  echo "the simulator failed:"; cat "$work/sim.log"; tail -n 20 "$work/a1.log"; exit 1
fi
n=$(ls "$work/dds" 2>/dev/null | wc -l)
[ "$n" = "$episodes" ] || { echo "expected $episodes records, got $n"; cat "$work/sim.log" "$work/a1.log"; exit 1; }
if ! diff -r "$work/eval" "$work/dds" > "$work/diff.txt"; then
  echo "the episodes with the aarch64 agent differ from the in-process ones:"; head -n 40 "$work/diff.txt"; exit 1
fi
if grep "missed deadlines" "$work/sim.log" | grep -v -q ", 0 missed deadlines"; then
  echo "a robot missed a deadline:"; cat "$work/sim.log"; exit 1
fi
rate=$(grep -o "[0-9]* ticks/s" "$work/sim.log" | tail -1)
echo "qemu: $episodes episodes identical, step for step, with robot 1 an aarch64 agent under qemu-user ($rate)"
