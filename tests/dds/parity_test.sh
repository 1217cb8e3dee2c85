#!/usr/bin/env bash
# Parity: an evaluation through `mapless launch` (a simulator process and one agent process per
# robot, over DDS, with 25 % loss in the communication module) gives the same episodes, step for
# step, as `mapless eval` in one process. This is the test that the distributed system is the
# same system. With ENVS > 1 the simulator hosts that many environments, whose samples travel in
# batches (one per robot and tick); the policies are then greedy (sampling draws from one stream
# per robot in the order the decisions are made, which interleaves environments), and the episodes
# that finish first are compared with the same episodes in one process. With BASELINE (openings)
# both drive the robots by that baseline: the hand-made explorer, whose memories of what was seen
# travel in the trajectory samples, through the same loss; or frontier, each agent keeping its own
# grid and sending its map updates on their own topic, taken through the same loss and delay.
# usage: parity_test.sh BIN SRC [EPISODES [CONFIG [ENVS [BASELINE [OPTIONS]]]]] (BASELINE - for none,
# when OPTIONS follow)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
episodes="${3:-4}"
cfg="${4:-$src/tests/data/parity_2robots_loss25.pbtxt}"
envs="${5:-1}"
mode=()
[ "$envs" -gt 1 ] && mode=(--greedy)
baseline="${6:-}"
[ "$baseline" = - ] && baseline=""
[ -n "$baseline" ] && mode+=(--baseline "$baseline")
# Further options of both runs (the baseline's), as one word: "--map-history 0".
[ -n "${7:-}" ] && read -r -a extra <<< "$7" && mode+=("${extra[@]}")
# The frontier agents keep their own grids and send their map updates: in one process, maps sent.
eval_mode=("${mode[@]}")
[ "$baseline" = frontier ] && eval_mode+=(--frontier-maps sent)
# Episode n has the same seed whatever the environment it runs in; with several environments the
# run's episodes are those that finished first, among the first episodes + envs.
"$bin/mapless" eval --config "$cfg" --episodes $((episodes + envs - 1)) "${eval_mode[@]}" --records "$work/eval" > "$work/eval.txt"
"$bin/mapless" launch --domain "$domain" --config "$cfg" --episodes "$episodes" --envs "$envs" "${mode[@]}" --out "$work/launch" > "$work/launch.txt" 2> "$work/launch.err" || {
  echo "mapless launch failed:"; cat "$work/launch.err"; tail -n 20 "$work/launch/"*.log; exit 1; }
n_launch=$(ls "$work/launch/records" | wc -l)
if [ "$n_launch" != "$episodes" ]; then
  echo "expected $episodes records over DDS, got $n_launch"; exit 1
fi
for f in "$work/launch/records"/*; do
  if ! diff "$work/eval/$(basename "$f")" "$f" > "$work/diff.txt"; then
    echo "distributed $(basename "$f") differs from the in-process one:"; head -n 40 "$work/diff.txt"; exit 1
  fi
done
grep -q "missed deadlines" "$work/launch.txt"
if grep -v ", 0 missed deadlines" "$work/launch.txt" | grep -q "missed deadlines"; then
  echo "a robot missed a deadline:"; cat "$work/launch.txt"; exit 1
fi
echo "parity: $episodes episodes identical, step for step, in one process and over DDS ($envs environment(s)${baseline:+, $baseline})"
