#!/usr/bin/env bash
# Parity: an evaluation through `mapless launch` (a simulator process and one agent process per
# robot, over DDS, with 25 % loss in the communication module) gives the same episodes, step for
# step, as `mapless eval` in one process. This is the test that the distributed system is the
# same system.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
episodes="${3:-4}"
cfg="${4:-$src/tests/data/parity_2robots_loss25.pbtxt}"
"$bin/mapless" eval --config "$cfg" --episodes "$episodes" --records "$work/eval" > "$work/eval.txt"
"$bin/mapless" launch --domain "$domain" --config "$cfg" --episodes "$episodes" --out "$work/launch" > "$work/launch.txt" 2> "$work/launch.err" || {
  echo "mapless launch failed:"; cat "$work/launch.err"; tail -n 20 "$work/launch/"*.log; exit 1; }
n_eval=$(ls "$work/eval" | wc -l)
n_launch=$(ls "$work/launch/records" | wc -l)
if [ "$n_eval" != "$episodes" ] || [ "$n_launch" != "$episodes" ]; then
  echo "expected $episodes records, got $n_eval in-process and $n_launch distributed"; exit 1
fi
if ! diff -r "$work/eval" "$work/launch/records" > "$work/diff.txt"; then
  echo "the distributed episodes differ from the in-process ones:"; head -n 40 "$work/diff.txt"; exit 1
fi
grep -q "missed deadlines" "$work/launch.txt"
if grep -v ", 0 missed deadlines" "$work/launch.txt" | grep -q "missed deadlines"; then
  echo "a robot missed a deadline:"; cat "$work/launch.txt"; exit 1
fi
echo "parity: $episodes episodes identical, step for step, in one process and over DDS"
