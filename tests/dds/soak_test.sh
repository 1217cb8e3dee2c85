#!/usr/bin/env bash
# Soak (bounded): a simulator and two agents over loopback UDP with 25 % loss in the communication
# module, for SOAK_EPISODES episodes (2,000 by default, about a minute here). The
# resident memory of every process stays flat (median of the last third of the samples within
# 2 MiB and 5 % of the median of the first third, after a warm-up), and the counts add up: every
# agent decided once per simulator tick, the loss model decided once per tick and link, what it
# let through plus what it dropped is what it decided, nothing arrived that was not sent, and a
# trajectory missing at its tick was one lost on the way.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
episodes="${SOAK_EPISODES:-2000}"
cfg="$src/tests/data/parity_2robots_loss25.pbtxt"
common=(--config "$cfg" --domain "$domain")
"$bin/mapless-agent" "${common[@]}" --robot-id 0 --verbose > "$work/a0.log" 2>&1 & a0=$!; pids+=($a0)
"$bin/mapless-agent" "${common[@]}" --robot-id 1 --verbose > "$work/a1.log" 2>&1 & a1=$!; pids+=($a1)
"$bin/mapless-sim" "${common[@]}" --episodes "$episodes" > "$work/sim.log" 2>&1 & sim=$!; pids+=($sim)
rss() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status" 2>/dev/null || true; }
while kill -0 "$sim" 2>/dev/null; do
  for name in sim a0 a1; do v=$(rss "${!name}"); [ -n "$v" ] && echo "$v" >> "$work/rss.$name"; done
  sleep 0.5
done
rc=0; wait "$sim" || rc=$?
[ "$rc" = 0 ] || { echo "the simulator failed ($rc):"; tail -n 20 "$work/sim.log"; exit 1; }
for p in "$a0" "$a1"; do wait "$p" || { echo "an agent failed:"; tail -n 5 "$work"/a*.log; exit 1; }; done
pids=()
# Memory: flat.
for name in sim a0 a1; do
  n=$(wc -l < "$work/rss.$name")
  [ "$n" -ge 30 ] || { echo "$name: only $n memory samples; the run was too short to judge"; exit 1; }
  w=$((n / 10)); t=$(((n - w) / 3))
  median() { sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
  first=$(sed -n "$((w + 1)),$((w + t))p" "$work/rss.$name" | median)
  last=$(tail -n "$t" "$work/rss.$name" | median)
  awk -v f="$first" -v l="$last" 'BEGIN { exit !(l <= f + 2048 && l <= f * 1.05) }' || {
    echo "$name: resident memory grew from $first kB to $last kB (medians of the first and last thirds)"; exit 1; }
  echo "$name: resident memory $first kB -> $last kB over $n samples"
done
# Counts.
ticks=$(sed -nE 's/^mapless-sim: ([0-9]+) ticks, .* tick latency.*/\1/p' "$work/sim.log" | tail -n 1)
n_episodes=$(grep -c "mapless-sim: episode" "$work/sim.log" || true)
[ "$n_episodes" = "$episodes" ] || { echo "$n_episodes of $episodes episodes reported"; exit 1; }
for r in 0 1; do
  o=$((1 - r))
  line=$(grep "link $o->$r:" "$work/a$r.log")
  read -r sent arrived let decided < <(echo "$line" | sed -E 's/.*: ([0-9]+) sent, ([0-9]+) arrived over DDS.*let ([0-9]+) of ([0-9]+) through.*/\1 \2 \3 \4/')
  decisions=$(sed -nE "s/^mapless-agent $r: ([0-9]+) decisions.*/\1/p" "$work/a$r.log")
  missing=$(sed -nE "s/^mapless-agent $r: .* ([0-9]+) trajectories missing.*/\1/p" "$work/a$r.log")
  [ "$decisions" = "$ticks" ] || { echo "agent $r: $decisions decisions for $ticks ticks"; exit 1; }
  [ "$sent" = "$ticks" ] || { echo "link $o->$r: $sent trajectories sent for $ticks ticks"; exit 1; }
  [ "$decided" = "$ticks" ] || { echo "link $o->$r: the loss model decided $decided times for $ticks ticks"; exit 1; }
  [ "$arrived" -le "$sent" ] || { echo "link $o->$r: $arrived arrived, more than the $sent sent"; exit 1; }
  [ "$missing" -le $((sent - arrived)) ] || { echo "agent $r: $missing missing but only $((sent - arrived)) lost on the way"; exit 1; }
  awk -v l="$let" -v d="$decided" 'BEGIN { p = 1 - l / d; exit !(p > 0.22 && p < 0.28) }' || {
    echo "link $o->$r: the loss model dropped $((decided - let)) of $decided, not about 25 %"; exit 1; }
  echo "link $o->$r: $sent sent, $arrived arrived, loss model let $let of $decided through, $missing missing, $decisions decisions"
done
echo "soak: $episodes episodes ($ticks ticks), memory flat, counts add up"
