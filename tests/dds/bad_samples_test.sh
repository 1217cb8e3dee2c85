#!/usr/bin/env bash
# Bad samples: while a publisher floods every mapless topic with malformed and out-of-range
# samples (NaN ranges and weights, robot and env ids out of range, far-future ticks, wrong sizes,
# rollouts whose lengths disagree, malformed batches), (1) an evaluation over DDS still gives exactly the episodes of
# the in-process evaluation, and every process counts and logs what it dropped; (2) distributed
# training still finishes, the trainer and the agents dropping the bad rollouts and updates.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
domain_args=(--domain "$domain")
cfg="$src/tests/data/parity_2robots_loss25.pbtxt"

"$bin/mapless" eval --config "$cfg" --episodes 500 --records "$work/eval" > "$work/eval.txt"
"$bin/mapless_inject" "${domain_args[@]}" --config "$cfg" --seconds 300 2> "$work/inject.err" &
inject_pid=$!
pids+=("$inject_pid")
sleep 1  # discovered by the agents before the run starts; the simulator (started last) may take a
# moment: a run long enough (500 episodes, several seconds even at 5,000 ticks/s) to meet it
"$bin/mapless" launch "${domain_args[@]}" --config "$cfg" --episodes 500 --mcap "$work/launch/run.mcap" --out "$work/launch" > "$work/launch.txt" 2> "$work/launch.err" || {
  echo "mapless launch failed under bad samples:"; cat "$work/launch.err"; tail -n 20 "$work/launch/"*.log; exit 1; }
if ! diff -r "$work/eval" "$work/launch/records" > "$work/diff.txt"; then
  echo "bad samples changed the episodes:"; head -n 40 "$work/diff.txt"; exit 1
fi
expect() {  # expect LOG TEXT: the log names the dropped kind
  grep -qF -- "$2" "$1" || { echo "$(basename "$1") does not report: $2"; echo "--- $1:"; cat "$1"; exit 1; }
}
for r in 0 1; do
  log="$work/launch/agent$r.log"
  expect "$log" "dropped a bad scan sample: non-finite value"
  expect "$log" "dropped a bad scan sample: value out of its domain"
  expect "$log" "dropped a bad scan sample: robot id out of range"
  expect "$log" "dropped a bad scan sample: too far in the future"
  # Batches that are malformed as a whole: empty, an env twice, an env outside the batch's part.
  expect "$log" "dropped a bad scan sample: wrong size"
  expect "$log" "dropped a bad scan sample: inconsistent lengths"
  expect "$log" "dropped a bad scan sample: env id out of range"
  expect "$log" "dropped a bad trajectory sample: non-finite value"
  expect "$log" "dropped a bad trajectory sample: wrong size"
  expect "$log" "dropped a bad trajectory sample: too far in the future"
  expect "$log" "dropped a bad trajectory sample: robot id out of range"
  expect "$log" "dropped samples: scan/non-finite value: "
  expect "$log" "dropped a bad episode_summary sample: wrong size"
  expect "$log" "dropped a bad episode_summary sample: env id out of range"
done
# The viewer (recording the run) drops what it reads of them, and followed every episode.
expect "$work/launch/view.log" "dropped a bad scan sample: non-finite value"
expect "$work/launch/view.log" "dropped a bad trajectory sample: wrong size"
expect "$work/launch/view.log" "dropped a bad action sample: value out of its domain"
expect "$work/launch/view.log" "dropped a bad links sample: robot id out of range"
expect "$work/launch/view.log" "dropped a bad links sample: inconsistent lengths"
expect "$work/launch/view.log" "dropped a bad episode_summary sample: wrong size"
expect "$work/launch/view.log" "500 episodes seen"
grep "ticks and" "$work/launch/view.log"
expect "$work/launch/sim.log" "dropped a bad action sample: value out of its domain"
expect "$work/launch/sim.log" "dropped a bad action sample: robot id out of range"
expect "$work/launch/sim.log" "dropped a bad action sample: too far in the future"
echo "evaluation under bad samples: 500 episodes identical to the in-process ones; every kind counted"

# Long enough (about 6 s here) for the new trainer and agents to discover the injector and take
# its samples: at 8,192 steps training could end before (it runs at 4,000 steps/s and more).
"$bin/mapless" launch "${domain_args[@]}" --config "$src/tests/data/train_2robots_room.pbtxt" --train --steps 24576 --out "$work/train" \
  > "$work/train.txt" 2> "$work/train.err" || {
  echo "mapless launch --train failed under bad samples:"; cat "$work/train.err"; tail -n 20 "$work/train/"*.log; exit 1; }
expect "$work/train/trainer.log" "dropped a bad rollout sample: wrong size"
expect "$work/train/trainer.log" "dropped a bad rollout sample: robot id out of range"
expect "$work/train/trainer.log" "24576 env steps"
for r in 0 1; do
  expect "$work/train/agent$r.log" "dropped a bad policy sample: wrong size"
  expect "$work/train/agent$r.log" "dropped a bad policy sample: non-finite value"
  expect "$work/train/agent$r.log" "dropped a bad feedback sample: non-finite value"
done
[ -s "$work/train/robot0.ckpt" ] && [ -s "$work/train/robot1.ckpt" ] || { echo "training under bad samples left no checkpoints"; exit 1; }
kill "$inject_pid" 2>/dev/null || true
wait "$inject_pid" 2>/dev/null || true
inject_pid=""
echo "bad samples: all dropped, counted and logged once per kind; evaluation unchanged, training finished"
