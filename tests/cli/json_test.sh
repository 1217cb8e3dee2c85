#!/usr/bin/env bash
# The JSON that mapless writes (eval --json, bench dds --json) read back by a reader we did not
# write (Node.js's JSON.parse, in check_json.js), checked against the schema of docs/json.md and
# against the figures the same commands print; then `mapless bench targets` reads both kinds of
# benchmark JSON and a corrupt file is refused with its name.
# usage: json_test.sh BIN SRC WORK
set -euo pipefail
bin="$1" src="$2" work="$3"
rm -rf "$work" && mkdir -p "$work"
command -v node >/dev/null || { echo "json: node is missing (deploy/install-deps.sh installs nodejs)"; exit 1; }
check() { node "$src/tests/cli/check_json.js" "$@"; }
# bench dds's domains from 70 on, none of them a DDS test's (not drawn from the process id).
export MAPLESS_DOMAIN=70

# eval: the table's figures and the file's are the same numbers.
"$bin/mapless" eval --config "$src/deploy/experiments/reference.pbtxt" --episodes 4 --greedy --json "$work/eval.json" > "$work/eval.txt"
row="$(grep -E '^\| [0-9.]+ \|' "$work/eval.txt")"
check eval "$work/eval.json" "$row"

# bench dds: two runs over loopback, one of which fails (a 208-input policy for one robot).
"$bin/mapless" bench dds --config "$src/tests/data/eight_robots.pbtxt" --agents 2 --ticks 200 --profiles udp_loopback \
  --out "$work/dds" --json "$work/dds_ok.json" > "$work/dds.txt"
check dds "$work/dds_ok.json" 2 ok
"$bin/mapless" bench dds --config "$src/tests/data/eight_robots.pbtxt" --agents 1 --ticks 100 --profiles udp_loopback \
  --out "$work/dds_fail" --json "$work/dds_fail.json" > /dev/null || true
check dds "$work/dds_fail.json" 1 failed

# train --json: a short run's summary.
"$bin/mapless" train --config "$src/deploy/experiments/simple_maze.pbtxt" --steps 2048 --threads 2 --out "$work/train" \
  --json "$work/train.json" > "$work/train.txt" 2>&1
check train "$work/train.json" "$(grep -E '^trained ' "$work/train.txt")"

# train-openings --json: a short run's summary.
"$bin/mapless" train-openings --config "$src/tests/data/seen_memory.pbtxt" --steps 1024 --envs 2 --out "$work/choice.pbtxt" \
  --json "$work/train_openings.json" > "$work/train_openings.txt" 2>&1
check train-openings "$work/train_openings.json" "$(grep -E '^trained ' "$work/train_openings.txt")"

# bench targets on Google Benchmark's JSON (one quick benchmark) and ours.
"$bin/mapless_core_bench" --benchmark_filter='BM_PolicyForward/208/1$|BM_ActorDecide' --benchmark_min_time=0.05 \
  --benchmark_out="$work/core.json" --benchmark_out_format=json > /dev/null
check core "$work/core.json"
"$bin/mapless" bench targets --core "$work/core.json" --dds "$work/dds_ok.json" --train "$work/train.json" > "$work/targets.txt"
grep -E '^\| policy forward, 208 inputs, batch 1 \| [0-9.]+ us \| <= 2 us \| (yes|\*\*no\*\*) \|$' "$work/targets.txt"
grep -E '^\| actor decision, 208 inputs, GRU core of 32 \| [0-9.]+ us, 43076 parameters \(168 KiB\) \| \(cost row\) \| - \|$' "$work/targets.txt"
grep -E '^\| actor decision, 208 inputs, feedforward \| [0-9.]+ us, 17796 parameters' "$work/targets.txt"
grep -E '^\| actor decision, 208 inputs, point encoder of 16 \| [0-9.]+ us, 19892 parameters \(78 KiB\) \| \(cost row\) \| - \|$' \
  "$work/targets.txt"
grep -E '^\| world step, 1 robot.* \| not measured \|' "$work/targets.txt"
grep -E '^\| DDS lockstep, 8 agents, shared memory \| not measured \|' "$work/targets.txt"
grep -E '^\| 100 M env steps .* \| not measured \(the run had fewer than 10 M steps\) \|' "$work/targets.txt"
grep -E '^\| training the general explorer .* \| not measured \|' "$work/targets.txt"
# The general explorer's run projected to its 90 M steps: loading once, the loop scaled by 15.
echo '{"experiment": "general", "env_steps": 6000000, "wall_s": 80, "threads": 2, "load_s": 12, "collecting_s": 60,
  "updating_s": 18}' > "$work/general_fast.json"
"$bin/mapless" bench targets --core "$work/core.json" --train-general "$work/general_fast.json" > "$work/general.txt"
grep -F '| training the general explorer (deploy/experiments/general.pbtxt), 90 M env steps (projected) | 20.2 min (loading 0.2, collecting 15.0, updating 4.5 min; from 6 M steps, 2 threads) | <= 25 min | yes |' "$work/general.txt"
echo '{"experiment": "general", "env_steps": 6000000, "wall_s": 120, "threads": 2, "load_s": 12, "collecting_s": 50,
  "updating_s": 66}' > "$work/general_slow.json"
"$bin/mapless" bench targets --core "$work/core.json" --train-general "$work/general_slow.json" > "$work/general.txt"
grep -E '^\| training the general explorer .* \| 30.2 min .* \| \*\*no\*\* \|$' "$work/general.txt"
# The shipped network with the opening action: the general run projected, then its fine-tuning's
# 1 M steps (loading once); missing, that row is not measured.
opening_row="| training the shipped network with the opening action, its whole recipe: general.pbtxt's 90 M env steps (projected), then general_opening.pbtxt's 1 M"
echo '{"experiment": "general_opening", "env_steps": 1000000, "wall_s": 240, "threads": 2, "load_s": 12, "collecting_s": 225,
  "updating_s": 15}' > "$work/general_opening.json"
"$bin/mapless" bench targets --core "$work/core.json" --train-general "$work/general_fast.json" \
  --train-general-opening "$work/general_opening.json" > "$work/opening.txt"
grep -F "$opening_row | 24.4 min (the general explorer 20.2, the opening action's fine-tuning 4.2 min) | <= 25 min | yes |" "$work/opening.txt"
"$bin/mapless" bench targets --core "$work/core.json" --train-general "$work/general_slow.json" \
  --train-general-opening "$work/general_opening.json" > "$work/opening.txt"
grep -F "$opening_row | 34.4 min (the general explorer 30.2, the opening action's fine-tuning 4.2 min) | <= 25 min | **no** |" "$work/opening.txt"
grep -F -- "- ${opening_row#| }: the general explorer's run alone is 30.2 of its 34.4 min" "$work/opening.txt"
"$bin/mapless" bench targets --core "$work/core.json" --train-general "$work/general_slow.json" \
  --train-general-opening "$work/nonexistent.json" > "$work/opening.txt" 2> /dev/null
grep -F "$opening_row | not measured (no run of general_opening.pbtxt of 0.5 M steps) | <= 25 min |" "$work/opening.txt"
grep -F -- "- training the general explorer (deploy/experiments/general.pbtxt), 90 M env steps (projected): 55 % of the loop is PPO's update" "$work/general.txt"
echo '{"experiment": "reference", "env_steps": 6000000, "wall_s": 120, "threads": 2}' > "$work/general_other.json"
"$bin/mapless" bench targets --core "$work/core.json" --train-general "$work/general_other.json" > "$work/general.txt"
grep -F '| not measured (the run was of reference) |' "$work/general.txt"
# With the memory: the same projection from a shorter run, and a miss blamed on collecting.
echo '{"experiment": "general_memory", "env_steps": 1000000, "wall_s": 120, "threads": 2, "load_s": 15, "collecting_s": 110,
  "updating_s": 9}' > "$work/general_memory.json"
"$bin/mapless" bench targets --core "$work/core.json" --train-general-memory "$work/general_memory.json" > "$work/general.txt"
grep -F '| training the general explorer with the memory of what was seen (deploy/experiments/general_memory.pbtxt), 90 M env steps (projected) | 180.2 min (loading 0.2, collecting 165.0, updating 13.5 min; from 1 M steps, 2 threads) | <= 25 min | **no** |' "$work/general.txt"
grep -F -- "- training the general explorer with the memory of what was seen (deploy/experiments/general_memory.pbtxt), 90 M env steps (projected): 92 % of the loop is collecting the rollouts (the memory's" "$work/general.txt"
grep -E '^\| training the general explorer \(deploy/experiments/general.pbtxt\).* \| not measured \|' "$work/general.txt"
echo '{"experiment": "general_memory", "env_steps": 400000, "wall_s": 50, "threads": 2}' > "$work/general_memory_short.json"
"$bin/mapless" bench targets --core "$work/core.json" --train-general-memory "$work/general_memory_short.json" > "$work/general.txt"
grep -F '| not measured (the run had fewer than 0.5 M steps) |' "$work/general.txt"
# A missed target says, after the table, what the same run measured about it: the machine's own
# two-thread ceiling beside a 2-thread ratio below 1.8, Fast DDS alone with the same batches beside
# 8 agents of 16 environments below 12 k env-steps/s.
cat > "$work/miss_core.json" <<'JSON'
{"benchmarks": [
 {"run_name": "BM_TrainReference/envs:4/threads:1/iterations:3", "run_type": "iteration", "env_steps_per_s": 100000},
 {"run_name": "BM_TrainReference/envs:4/threads:2/iterations:3", "run_type": "iteration", "env_steps_per_s": 150000},
 {"run_name": "BM_IndependentLoops/threads:1/real_time", "run_type": "iteration", "loops_per_s": 1000},
 {"run_name": "BM_IndependentLoops/threads:2/real_time", "run_type": "iteration", "loops_per_s": 1620}]}
JSON
echo '[{"agents": 8, "envs": 16, "profile": "shm", "ok": true, "ticks": 3000, "ticks_per_s": 400, "raw_ticks_per_s": 1250,
  "busy_cores": 1.6, "cpu_per_tick_us": 4000}]' > "$work/miss_envs.json"
"$bin/mapless" bench targets --core "$work/miss_core.json" --dds-envs "$work/miss_envs.json" --dds "$work/dds_ok.json" \
  > "$work/miss.txt"
grep -E '^\| in-process training, reference experiment \(4 envs\), 2 threads against 1 \| 1.50 x .* \*\*no\*\* \|$' "$work/miss.txt"
grep -F -- "- in-process training, reference experiment (4 envs), 2 threads against 1: two threads of a loop that shares nothing (BM_IndependentLoops) ran at 1.62 x one" "$work/miss.txt"
grep -F -- "- DDS lockstep, 8 agents, 16 environments per sample, shared memory: Fast DDS alone, the same batches right after, ran at 20.0 k env-steps/s; mapless kept 1.60 cores busy at 4000 us of CPU per tick, 31.2 us per robot and environment" "$work/miss.txt"
head -c 40 "$work/core.json" > "$work/truncated.json"
if "$bin/mapless" bench targets --core "$work/truncated.json" --dds "$work/dds_ok.json" 2> "$work/err.txt"; then
  echo "json: a truncated file was taken as valid"; exit 1
fi
grep -F "truncated.json: not JSON" "$work/err.txt"
# JSON of another layout: refused with the file named, nothing printed.
echo '[{"agents": "two", "profile": "shm"}]' > "$work/layout.json"
if "$bin/mapless" bench targets --core "$work/core.json" --dds "$work/layout.json" > "$work/layout.txt" 2> "$work/err.txt"; then
  echo "json: a run with a text agent count was taken"; exit 1
fi
grep -F "layout.json: unexpected layout" "$work/err.txt"
[ ! -s "$work/layout.txt" ] || { echo "json: a table was printed from a bad file"; exit 1; }
echo "json: eval and bench dds files read by Node.js, bench targets read both"
