#!/usr/bin/env bash
# The loss each run reports per link: over 5,000 or more trajectory messages between two agent
# processes, the loss measured from the communication module's decisions is within 2 points of
# the configured 25 %, and every message crossed DDS (loopback UDP loses none).
set -euo pipefail
bin="$1"
src="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$bin/mapless" launch --config "$src/tests/data/parity_2robots_loss25.pbtxt" --episodes 80 --out "$work/run" > "$work/out.txt" 2> "$work/err.txt" || {
  echo "mapless launch failed:"; cat "$work/err.txt"; exit 1; }
grep ": link " "$work/out.txt"
n=0
while read -r line; do
  sent=$(echo "$line" | sed -E 's/.*: ([0-9]+) sent.*/\1/')
  arrived=$(echo "$line" | sed -E 's/.* ([0-9]+) arrived over DDS.*/\1/')
  model=$(echo "$line" | sed -E 's/.*through \(([0-9.]+) % lost\).*/\1/')
  [ "$sent" -ge 5000 ] || { echo "only $sent messages on a link"; exit 1; }
  [ "$arrived" -eq "$sent" ] || { echo "DDS lost $((sent - arrived)) of $sent trajectories on loopback"; exit 1; }
  awk -v m="$model" 'BEGIN { exit !(m >= 23 && m <= 27) }' || { echo "measured loss $model % is not within 2 points of 25 %"; exit 1; }
  n=$((n + 1))
done < <(grep ": link " "$work/out.txt")
[ "$n" -eq 2 ] || { echo "expected 2 link reports, got $n"; exit 1; }
echo "loss per link: within 2 points of 25 % over 5,000+ messages on both links"
