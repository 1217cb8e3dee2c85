#!/usr/bin/env bash
# Lossy communication: teams of 2 and 4 robots with the shipped both-learning
# two-robot policies (deploy/experiments/reference_2robots_both.pbtxt; with 4 robots, robots 0 and
# 2 run its robot 0, robots 1 and 3 its robot 1, each hearing the others merged) through the real
# distributed processes (`mapless launch`: a simulator and one agent process per robot over loopback
# UDP), with trajectory messages lost (a) in the communication module (Bernoulli 0 to 100 %, and
# bursty Gilbert-Elliott) and (b) in the middleware (Fast DDS's test UDP transport drops that share
# of the agents' outgoing trajectory datagrams; a receiver waits 10 ms, then goes on without).
# "Measured loss" is what the agents reported: per link, what the module let through; per sender,
# the datagrams its transport dropped. Writes docs/results/loss.md and the section of docs/experiments.md between the loss markers.
# Usage: deploy/sweeps/loss.sh [EPISODES]   (default 30)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin loss 30 "$@"
base="$MAPLESS_ROOT/deploy/experiments/reference_2robots_both.pbtxt"

team() {  # team N > experiment file with N robots, paths absolute
  local n="$1"
  sweep_experiment "$base" | sed -e "s|num_robots: 2|num_robots: $n|" | awk '/^robot \{/ { skip = 1 } !skip { print } skip && /^\}/ { skip = 0 }'
  for r in $(seq 0 $((n - 1))); do
    echo "robot { listen: true policy: \"$MAPLESS_ROOT/deploy/policies/reference_2robots_both/robot$((r % 2)).ckpt\" }"
  done
}

run() {  # run ROBOTS WHERE LABEL COMM-BLOCK
  local n="$1" where="$2" label="$3" cfg="$work/exp.pbtxt" measured
  team "$n" > "$cfg"
  printf '%s\n' "$4" >> "$cfg"
  echo "  $n robots, $where, $label" >&2
  "$MAPLESS_BUILD/bin/mapless" launch --config "$cfg" --episodes "$episodes" --greedy --out "$work/run" > "$work/out.txt" 2> "$work/err.txt" || {
    echo "launch failed for $n robots, $where, $label" >&2; cat "$work/err.txt" >&2; exit 1; }
  # module: what each receiver's loss model let through; middleware: what each sender's transport
  # dropped (its own count: with every datagram lost a receiver has no sequence numbers to go by).
  if [ "$where" = middleware ]; then
    grep -h "transport dropped" "$work/run/"*.log | sed 's/.*(\([0-9.]*\) %).*/lost \1/' > "$work/lost.txt"
  else
    grep ": link " "$work/out.txt" | sed 's/.*through (\([0-9.]*\) % lost).*/lost \1/' > "$work/lost.txt"
  fi
  awk -v label="$label" -v where="$where" -v n="$n" '
    FNR == NR { lost += $2; links++; next }
    /^episode / { e++; r = $0; sub(/.*exploration rate /, "", r); sub(/,.*/, "", r); rate += r
                  p = $0; sub(/.*path per robot /, "", p); sub(/ m.*/, "", p); path += p
                  if ($0 ~ /success/) ok++ }
    END { printf "| %d | %s | %s | %.1f | %.3f | %.2f | %.2f |\n", n, where, label, links ? lost / links : 0, rate / e, path / e, ok / e }' "$work/lost.txt" "$work/out.txt"
}

{
  echo "Measured by \`deploy/sweeps/loss.sh $episodes\` ($episodes episodes per row, greedy, seed 1) on $(sweep_machine)."
  echo "Reference map; mean team exploration"
  echo "rate, mean path per robot (m), share of episodes that reached 93 %; measured loss averaged over the links."
  echo
  echo "| robots | where | loss | measured loss (%) | exploration rate | path per robot (m) | success |"
  echo "|---|---|---|---|---|---|---|"
  for n in 2 4; do
    for p in 0 0.1 0.25 0.5 0.75 1.0; do
      run "$n" module "Bernoulli $p" "comm { bernoulli { p: $p } }"
    done
    run "$n" module "Gilbert-Elliott (0.05 -> bad, 0.3 -> good)" "comm { gilbert_elliott { p_good_to_bad: 0.05 p_bad_to_good: 0.3 } }"
    for p in 0.1 0.25 0.5 0.75 1.0; do
      run "$n" middleware "$p of datagrams" "comm { transport_loss: $p exchange_timeout_ms: 10 }"
    done
  done
} > "$out.tmp"
sweep_publish loss "$out"
