#!/usr/bin/env bash
# The loss each run reports per link: over 5,000 or more trajectory messages between two agent
# processes, the measured loss is within 2 points of the configured 25 %. Mode `model`: loss in
# the communication module, measured from its decisions, and every message crossed DDS (loopback
# UDP loses none). Mode `transport`: loss in the middleware, measured from sequence numbers.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
mode="${3:-model}"
episodes="${4:-80}"
cfg="$src/tests/data/parity_2robots_loss25.pbtxt"
[ "$mode" = transport ] && cfg="$src/tests/data/transport_loss25.pbtxt"
"$bin/mapless" launch --domain "$domain" --config "$cfg" --episodes "$episodes" --out "$work/run" > "$work/out.txt" 2> "$work/err.txt" || {
  echo "mapless launch failed:"; cat "$work/err.txt"; exit 1; }
grep ": link " "$work/out.txt"
n=0
while read -r line; do
  sent=$(echo "$line" | sed -E 's/.*: ([0-9]+) sent.*/\1/')
  arrived=$(echo "$line" | sed -E 's/.* ([0-9]+) arrived over DDS.*/\1/')
  model=$(echo "$line" | sed -E 's/.*through \(([0-9.]+) % lost\).*/\1/')
  dds=$(echo "$line" | sed -E 's/.*arrived over DDS \(([0-9.]+) % lost\).*/\1/')
  [ "$sent" -ge 5000 ] || { echo "only $sent messages on a link"; exit 1; }
  if [ "$mode" = model ]; then
    [ "$arrived" -eq "$sent" ] || { echo "DDS lost $((sent - arrived)) of $sent trajectories on loopback"; exit 1; }
    measured="$model"
  else
    measured="$dds"
  fi
  awk -v m="$measured" 'BEGIN { exit !(m >= 23 && m <= 27) }' || { echo "measured loss $measured % is not within 2 points of 25 %"; exit 1; }
  n=$((n + 1))
done < <(grep ": link " "$work/out.txt")
[ "$n" -eq 2 ] || { echo "expected 2 link reports, got $n"; exit 1; }
echo "loss per link ($mode): within 2 points of 25 % over 5,000+ messages on both links"
