#!/usr/bin/env bash
# Footprint of the agent, for the table of docs/robots.md: stripped binary
# sizes (x86-64 and the aarch64 cross build), policy file sizes, resident and virtual memory
# during a 1-robot run (with the default stack limit and with the unit's LimitSTACK=1M), and
# decision latency (last input in to action out) natively and, for aarch64, under qemu-user.
# An emulated agent's memory figures include qemu's own; its latency is the emulator's, not a board's.
# Needs build/ (deploy/test.sh or mapless_build) and build-aarch64/ (deploy/build-aarch64.sh).
# usage: footprint.sh [EPISODES]   (default 20)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
episodes="${1:-20}"
bin="$MAPLESS_BUILD/bin"
xbuild="${MAPLESS_AARCH64_BUILD:-$(dirname "$MAPLESS_BUILD")/build-aarch64}"
[ -x "$bin/mapless-sim" ] || { echo "footprint: no native build in $MAPLESS_BUILD (run deploy/test.sh or deploy/bench.sh first)" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cfg="$MAPLESS_ROOT/deploy/experiments/reference.pbtxt"
domain=$((100 + $$ % 50))

strip -o "$work/agent.x86" "$bin/mapless-agent"
echo "| what | value |"
echo "|---|---|"
echo "| mapless-agent stripped, x86-64 | $(( $(stat -c %s "$work/agent.x86") / 1024 )) KiB |"
if [ -x "$xbuild/bin/mapless-agent" ]; then
  aarch64-linux-gnu-strip -o "$work/agent.arm" "$xbuild/bin/mapless-agent"
  echo "| mapless-agent stripped, aarch64 (MAPLESS_AGENT_ONLY) | $(( $(stat -c %s "$work/agent.arm") / 1024 )) KiB |"
fi
libs=$(ldd "$bin/mapless-agent" | awk '/=>/ {print $3}' | xargs stat -L -c %s | awk '{s += $1} END {printf "%d", s / 1048576}')
echo "| shared libraries it loads (Fast DDS, Protobuf, libstdc++, ...), x86-64 | $libs MiB |"
for p in reference/robot0.ckpt reference_2robots/robot1.ckpt; do
  echo "| policy file $p (training checkpoint) | $(( $(stat -c %s "$MAPLESS_ROOT/deploy/policies/$p") / 1024 )) KiB |"
  "$bin/mapless" export-policy --in "$MAPLESS_ROOT/deploy/policies/$p" --out "$work/actor.policy" > /dev/null
  echo "| the same, actor only (\`mapless export-policy\`) | $(( $(stat -c %s "$work/actor.policy") / 1024 )) KiB |"
done

# One run: the agent's peak RSS and virtual size (sampled every 20 ms) and its latency line.
run() {  # run LABEL STACK_KIB MALLOC_ARENA_MAX('' = glibc's default) AGENT_COMMAND...
  local label="$1" stack="$2" arenas="$3"; shift 3
  (ulimit -s "$stack"; if [ -n "$arenas" ]; then export MALLOC_ARENA_MAX="$arenas"; fi; exec "$@" --config "$cfg" --domain "$domain" --robot-id 0 --greedy --verbose) > "$work/agent.log" 2>&1 &
  local agent=$!
  "$bin/mapless-sim" --config "$cfg" --domain "$domain" --episodes "$episodes" > "$work/sim.log" 2>&1 &
  local sim=$! rss=0 vsz=0 threads=0
  while kill -0 "$agent" 2>/dev/null; do
    if [ -r "/proc/$agent/status" ]; then
      read -r r v t < <(awk '/^VmRSS/ {r=$2} /^VmSize/ {v=$2} /^Threads/ {t=$2} END {print r+0, v+0, t+0}' "/proc/$agent/status" 2>/dev/null || echo "0 0 0")
      [ "$r" -gt "$rss" ] && rss=$r
      [ "$v" -gt "$vsz" ] && vsz=$v
      [ "$t" -gt "$threads" ] && threads=$t
    fi
    sleep 0.02
  done
  wait "$sim" || { echo "footprint: the simulator failed:"; cat "$work/sim.log"; exit 1; }
  local lat
  lat=$(sed -n 's/.*decision latency (last input in to action out) p50 \([0-9.]*\) us, p99 \([0-9.]*\) us/p50 \1 us, p99 \2 us/p' "$work/agent.log")
  [ -n "$lat" ] || { echo "footprint: no latency line from the agent:"; cat "$work/agent.log"; exit 1; }
  echo "| $label: peak resident memory | $((rss / 1024)) MiB ($rss KiB) |"
  echo "| $label: peak virtual size, threads | $((vsz / 1024)) MiB, $threads threads |"
  echo "| $label: decision latency | $lat |"
  domain=$((domain + 1))
}
run "x86-64, glibc defaults (8 MiB stacks, malloc arenas per thread)" 8192 "" "$bin/mapless-agent"
run "x86-64, the unit's LimitSTACK=1M and MALLOC_ARENA_MAX=1" 1024 1 "$bin/mapless-agent"
qemu_ok=0
if [ -x "$xbuild/bin/mapless-agent" ] && [ -f "$xbuild/tests/libmapless_qemu_shim.so" ]; then
  qemu_ok=1
  # Emulated: the latency is qemu's, not a board's; the memory figures include the emulator.
  run "aarch64 under qemu-user (emulated)" 1024 1 qemu-aarch64-static -E "LD_PRELOAD=$xbuild/tests/libmapless_qemu_shim.so" "$xbuild/bin/mapless-agent"
fi
# Other actors on the same run, each fine-tuned briefly from the reference policy here, since what
# they cost does not depend on what they learned: LABEL NETWORK (the experiment's ppo.network).
other_actor() {
  local label="$1" network="$2" name
  name=$(echo "$label" | tr -c 'a-z0-9\n' '_')
  sed -e "s|\"\.\./\.\./|\"$MAPLESS_ROOT/|g" -e "s|\"\.\./policies|\"$MAPLESS_ROOT/deploy/policies|g" \
    -e 's|^\( *\)policy: \(.*\)|\1init: \2|' "$cfg" > "$work/$name.pbtxt"
  printf 'ppo { network { %s } }\n' "$network" >> "$work/$name.pbtxt"
  "$bin/mapless" train --config "$work/$name.pbtxt" --steps 8192 --out "$work/$name" > "$work/train.log" 2>&1 ||
    { echo "footprint: training the actor with a $label failed:"; cat "$work/train.log"; exit 1; }
  local policy="$work/$name/robot0.ckpt"
  echo "| policy file of the same actor with a $label (training checkpoint) | $(( $(stat -c %s "$policy") / 1024 )) KiB |"
  "$bin/mapless" export-policy --in "$policy" --out "$work/$name.policy" > /dev/null
  echo "| the same, actor only (\`mapless export-policy\`) | $(( $(stat -c %s "$work/$name.policy") / 1024 )) KiB |"
  run "$label, x86-64, the unit's LimitSTACK=1M and MALLOC_ARENA_MAX=1" 1024 1 "$bin/mapless-agent" --policy "$policy"
  if [ "$qemu_ok" = 1 ]; then
    run "$label, aarch64 under qemu-user (emulated)" 1024 1 qemu-aarch64-static -E "LD_PRELOAD=$xbuild/tests/libmapless_qemu_shim.so" \
      "$xbuild/bin/mapless-agent" --policy "$policy"
  fi
}
other_actor "GRU core of 32" "gru_hidden: 32"
other_actor "point encoder of 16" "point_features: 16"
# The map-free explorer with the shipped learned choice of opening: its memory, router and walking
# and a pointer over its openings, on the same 1-robot run.
choice="$MAPLESS_ROOT/deploy/policies/openings/choice.pbtxt"
echo "| policy file openings/choice.pbtxt (the learned choice of opening, text format) | $(( $(stat -c %s "$choice") / 1024 )) KiB |"
run "map-free explorer, learned choice of opening, x86-64, the unit's LimitSTACK=1M and MALLOC_ARENA_MAX=1" 1024 1 \
  "$bin/mapless-agent" --baseline openings --openings-policy "$choice"
if [ "$qemu_ok" = 1 ]; then
  run "map-free explorer, learned choice of opening, aarch64 under qemu-user (emulated)" 1024 1 qemu-aarch64-static \
    -E "LD_PRELOAD=$xbuild/tests/libmapless_qemu_shim.so" "$xbuild/bin/mapless-agent" --baseline openings --openings-policy "$choice"
fi
# The general network with the memory of what was seen in its state and the opening action
# (general_opening.pbtxt on the reference map alone): its own decisions and, when it hands a step
# over, the map-free explorer's with the learned choice.
awk -v root="$MAPLESS_ROOT" '
  /^map: / { if (!done) print "map: \"" root "/simulator/maps/seed/reference.txt\""; done = 1; next }
  /^generated_maps \{/ { skip = 1; next }
  skip && /^\}/ { skip = 0; next }
  skip { next }
  { gsub(/"\.\.\/policies/, "\"" root "/deploy/policies"); print }' "$MAPLESS_ROOT/deploy/experiments/general_opening.pbtxt" > "$work/opening.pbtxt"
policy="$MAPLESS_ROOT/deploy/policies/general_opening/robot0.ckpt"
echo "| policy file general_opening/robot0.ckpt (the general network reading the memory, with the opening action; training checkpoint) | $(( $(stat -c %s "$policy") / 1024 )) KiB |"
"$bin/mapless" export-policy --in "$policy" --out "$work/opening.policy" > /dev/null
echo "| the same, actor only (\`mapless export-policy\`) | $(( $(stat -c %s "$work/opening.policy") / 1024 )) KiB |"
reference_cfg="$cfg" cfg="$work/opening.pbtxt"
run "general network with the memory and the opening action, x86-64, the unit's LimitSTACK=1M and MALLOC_ARENA_MAX=1" 1024 1 "$bin/mapless-agent"
if [ "$qemu_ok" = 1 ]; then
  run "general network with the memory and the opening action, aarch64 under qemu-user (emulated)" 1024 1 qemu-aarch64-static \
    -E "LD_PRELOAD=$xbuild/tests/libmapless_qemu_shim.so" "$xbuild/bin/mapless-agent"
fi
cfg="$reference_cfg"
echo
echo "footprint: $episodes episodes of the 1-robot reference run per row, $(nproc) cores, $(uname -m), $(date -u +%Y-%m-%d)"
