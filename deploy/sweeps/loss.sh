#!/usr/bin/env bash
# Lossy communication, first sweep (issue 5): the two-robot reference policies (both learning,
# deploy/experiments/reference_2robots_both.pbtxt) run through the real distributed processes
# (`mapless launch`: simulator + 2 agents over loopback UDP) with Bernoulli loss of trajectory
# messages in the communication module at 0, 10, 25, 50, 75, 100 %, and with bursty
# (Gilbert-Elliott) loss. Prints a markdown table: mean team exploration rate and path per robot.
# Usage: deploy/sweeps/loss.sh [EPISODES]   (default 30)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
"$MAPLESS_ROOT/deploy/install-deps.sh" >/dev/null
mapless_build >/dev/null
episodes="${1:-30}"
base="$MAPLESS_ROOT/deploy/experiments/reference_2robots_both.pbtxt"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
run() {  # run LABEL COMM-BLOCK
  local cfg="$work/exp.pbtxt"
  sed -e "s|\"\.\./\.\./|\"$MAPLESS_ROOT/|g" -e "s|\"\.\./policies|\"$MAPLESS_ROOT/deploy/policies|g" "$base" > "$cfg"
  printf '%s\n' "$2" >> "$cfg"
  "$MAPLESS_ROOT/build/bin/mapless" launch --config "$cfg" --episodes "$episodes" --greedy --out "$work/run" > "$work/out.txt" 2> "$work/err.txt" || {
    echo "launch failed for $1" >&2; cat "$work/err.txt" >&2; exit 1; }
  awk -v label="$1" '
    /^episode / { n++; r = $0; sub(/.*exploration rate /, "", r); sub(/,.*/, "", r); rate += r
                  p = $0; sub(/.*path per robot /, "", p); sub(/ m.*/, "", p); path += p
                  if ($0 ~ /success/) ok++ }
    /link/ { l = $0; sub(/.*through \(/, "", l); sub(/ % lost.*/, "", l); lost += l; links++ }
    END { printf "| %s | %.1f | %.3f | %.2f | %.2f |\n", label, links ? lost / links : 0, rate / n, path / n, ok / n }' "$work/out.txt"
}
echo "| loss | measured loss (%) | exploration rate | path per robot (m) | success |"
echo "|---|---|---|---|---|"
for p in 0 0.1 0.25 0.5 0.75 1.0; do
  run "Bernoulli $p" "comm { bernoulli { p: $p } }"
done
run "Gilbert-Elliott (0.05 -> bad, 0.3 -> good, 100 % loss when bad)" "comm { gilbert_elliott { p_good_to_bad: 0.05 p_bad_to_good: 0.3 } }"
