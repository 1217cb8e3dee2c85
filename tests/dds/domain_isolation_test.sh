#!/usr/bin/env bash
# Domain isolation (security off): two distributed evaluations of the same experiment, at the same
# time, in DDS domains D and D+1. Had they seen each other, each simulator would take the other's
# actions for the same (env, robot, episode, tick) and each agent two simulators' scans; instead
# both give the in-process episodes exactly (tests/dds/parity_test.sh checks that, with no
# missed deadline).
set -euo pipefail
default_domain=30
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
d="$domain"
MAPLESS_TEST_DOMAIN="$d" "$src/tests/dds/parity_test.sh" "$bin" "$src" 6 > "$work/a.txt" 2>&1 & a=$!
pids+=("$a")
MAPLESS_TEST_DOMAIN="$((d + 1))" "$src/tests/dds/parity_test.sh" "$bin" "$src" 6 > "$work/b.txt" 2>&1 & b=$!
pids+=("$b")
ra=0; wait "$a" || ra=$?
rb=0; wait "$b" || rb=$?
if [ "$ra" != 0 ] || [ "$rb" != 0 ]; then
  echo "runs in domains $d and $((d + 1)) disturbed each other:"; cat "$work/a.txt" "$work/b.txt"; exit 1
fi
echo "domain isolation: runs in domains $d and $((d + 1)) at once each gave the in-process episodes"
