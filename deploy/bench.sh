#!/usr/bin/env bash
# The benchmark suite: the in-process benchmarks (Google Benchmark, tests/bench/core_bench.cpp;
# JSON in build/bench/core.json), then the DDS lockstep (deploy/bench-dds.sh: 1, 2, 4 and 8 agents
# on shared memory and loopback UDP; JSON in build/bench/dds.json), then a training run of the
# reference experiment on every core (TRAIN_STEPS env steps, default 10,240,000 (20,000 updates of 512), about a minute here;
# JSON in build/bench/train.json; TRAIN=0 skips it), then the general explorer's training
# (deploy/experiments/general.pbtxt on every core, GENERAL_STEPS env steps, default 6,000,000,
# about 3 minutes here, projected to its 90 M; JSON in build/bench/train_general.json; GENERAL=0
# skips it), then the same with the memory of what was seen (deploy/experiments/general_memory.pbtxt,
# GENERAL_MEMORY_STEPS env steps, default 1,000,000, about 2.5 minutes here, projected to the same
# 90 M; JSON in build/bench/train_general_memory.json; GENERAL_MEMORY=0 skips it), then the
# shipped network's fine-tuning with the opening action (deploy/experiments/general_opening.pbtxt,
# GENERAL_OPENING_STEPS env steps, default its 1,000,000, about 4.5 minutes here, added to the general
# run's projection: the shipped network's whole recipe; JSON in build/bench/train_general_opening.json;
# GENERAL_OPENING=0 skips it), then the two-robot reference experiment
# trained in one process and over DDS side by side (PAIR_STEPS env steps each, default 200,000;
# TRAIN_PAIR=0 skips it), then large maps (mapless bench world: mapless eval
# on open 1,000 x 1,000 and 4,000 x 4,000 maps, wall time and peak memory; JSON in
# build/bench/world.json; WORLD=0 skips it), then the Python module's VectorEnv against the same
# loop in C++ (deploy/bench-python.py; JSON in build/bench/python.json; PYTHON=0 skips it), then one table of the suite's targets beside what was
# measured and, for each target missed, what the same run measured about it (mapless bench
# targets, which reads the JSON files).
# The repetitions of the in-process benchmarks are interleaved at random, so that a slow spell of
# this shared machine does not fall on one benchmark alone (the thread ratio compares two).
# Pass Google Benchmark options through, e.g. --benchmark_filter=WorldStep; DDS_TICKS sets the
# DDS run length (default 30000; ENVS_TICKS that of the runs with many environments, 3000), DDS=0
# skips it.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
"$MAPLESS_ROOT/deploy/install-deps.sh"
mapless_build >/dev/null
mkdir -p "$MAPLESS_BUILD/bench"
out="$MAPLESS_BUILD/bench/core.json"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1)" >&2
"$MAPLESS_BUILD/bin/mapless_core_bench" --benchmark_out="$out" --benchmark_out_format=json \
  --benchmark_repetitions="${REPETITIONS:-3}" --benchmark_report_aggregates_only=true \
  --benchmark_enable_random_interleaving=true "$@"
echo "JSON: $out" >&2
dds_json="$MAPLESS_BUILD/bench/dds.json"
if [ "${DDS:-1}" != 0 ]; then
  "$MAPLESS_ROOT/deploy/bench-dds.sh" "${DDS_TICKS:-30000}"
  echo "JSON: $dds_json" >&2
else
  dds_json="(skipped: DDS=0)"  # not an older run's file
fi
# bench_train VAR SWITCH EXPERIMENT STEPS JSON: a training run of the experiment into JSON, unless
# the switch is 0; VAR names the JSON for bench targets (a word that is no file when skipped).
bench_train() {
  local -n json_var="$1"
  if [ "$2" != 0 ]; then
    local out
    out="$(mktemp -d)"
    "$MAPLESS_BUILD/bin/mapless" train --config "$MAPLESS_ROOT/deploy/experiments/$3" --steps "$4" --out "$out" \
      --json "$5" >&2
    rm -rf "$out"
    echo "JSON: $5" >&2
    json_var="$5"
  else
    json_var="(skipped)"  # not an older run's file
  fi
}
bench_train train_json "${TRAIN:-1}" reference.pbtxt "${TRAIN_STEPS:-10240000}" "$MAPLESS_BUILD/bench/train.json"
bench_train general_json "${GENERAL:-1}" general.pbtxt "${GENERAL_STEPS:-6000000}" "$MAPLESS_BUILD/bench/train_general.json"
bench_train general_memory_json "${GENERAL_MEMORY:-1}" general_memory.pbtxt "${GENERAL_MEMORY_STEPS:-1000000}" \
  "$MAPLESS_BUILD/bench/train_general_memory.json"
bench_train general_opening_json "${GENERAL_OPENING:-1}" general_opening.pbtxt "${GENERAL_OPENING_STEPS:-1000000}" \
  "$MAPLESS_BUILD/bench/train_general_opening.json"
# Distributed training beside in-process training of the same experiment (TRAIN_PAIR=0 skips it).
pair_inproc="$MAPLESS_BUILD/bench/train_pair_inproc.json" pair_dds="$MAPLESS_BUILD/bench/train_pair_dds.json"
lag_inproc="$MAPLESS_BUILD/bench/train_lag_inproc.json" lag_dds="$MAPLESS_BUILD/bench/train_lag_dds.json"
wide_inproc="$MAPLESS_BUILD/bench/train_wide_inproc.json" wide_dds="$MAPLESS_BUILD/bench/train_wide_dds.json"
if [ "${TRAIN_PAIR:-1}" != 0 ]; then
  pair_cfg="$MAPLESS_ROOT/deploy/experiments/reference_2robots_both.pbtxt" pair_out="$(mktemp -d)"
  "$MAPLESS_BUILD/bin/mapless" train --config "$pair_cfg" --steps "${PAIR_STEPS:-200000}" --out "$pair_out/inproc" \
    --json "$pair_inproc" >&2
  "$MAPLESS_BUILD/bin/mapless" launch --config "$pair_cfg" --train --envs 4 --steps "${PAIR_STEPS:-200000}" \
    --out "$pair_out/dds" --json "$pair_dds" >&2
  # The same experiment with 16 environments on both sides and the agents acting on while the
  # trainer updates (train.policy_lag 1): what distributed training can do here.
  lag_cfg="$pair_out/reference_2robots_both_lag.pbtxt"
  sed -e "s|\"\.\./\.\./|\"$MAPLESS_ROOT/|g" -e "s|\"\.\./policies|\"$MAPLESS_ROOT/deploy/policies|g" \
    -e 's|^train {|ppo { num_envs: 16 }\ntrain {\n  policy_lag: 1|' "$pair_cfg" > "$lag_cfg"
  "$MAPLESS_BUILD/bin/mapless" train --config "$lag_cfg" --steps "${PAIR_STEPS:-200000}" --out "$pair_out/lag_inproc" \
    --json "$lag_inproc" >&2
  "$MAPLESS_BUILD/bin/mapless" launch --config "$lag_cfg" --train --envs 16 --steps "${PAIR_STEPS:-200000}" \
    --out "$pair_out/lag_dds" --json "$lag_dds" >&2
  # And with 64 environments per sample over shared memory: a tick's fixed costs spread over four
  # times the environments.
  wide_cfg="$pair_out/reference_2robots_both_wide.pbtxt"
  sed -e 's|num_envs: 16|num_envs: 64|' "$lag_cfg" > "$wide_cfg"
  "$MAPLESS_BUILD/bin/mapless" train --config "$wide_cfg" --steps "${WIDE_STEPS:-400000}" --out "$pair_out/wide_inproc" \
    --json "$wide_inproc" >&2
  "$MAPLESS_BUILD/bin/mapless" launch --config "$wide_cfg" --train --envs 64 --steps "${WIDE_STEPS:-400000}" \
    --profile shm --out "$pair_out/wide_dds" --json "$wide_dds" >&2
  rm -rf "$pair_out"
  echo "JSON: $pair_inproc, $pair_dds, $lag_inproc, $lag_dds, $wide_inproc, $wide_dds" >&2
else
  pair_inproc="(skipped: TRAIN_PAIR=0)" pair_dds="(skipped: TRAIN_PAIR=0)"
  lag_inproc="(skipped: TRAIN_PAIR=0)" lag_dds="(skipped: TRAIN_PAIR=0)"
  wide_inproc="(skipped: TRAIN_PAIR=0)" wide_dds="(skipped: TRAIN_PAIR=0)"
fi
world_json="$MAPLESS_BUILD/bench/world.json"
if [ "${WORLD:-1}" != 0 ]; then
  world_out="$(mktemp -d)"
  "$MAPLESS_BUILD/bin/mapless" bench world --config "$MAPLESS_ROOT/deploy/experiments/reference.pbtxt" \
    --out "$world_out" --json "$world_json" >&2
  rm -rf "$world_out"
  echo "JSON: $world_json" >&2
else
  world_json="(skipped: WORLD=0)"
fi
# The Python module's VectorEnv against the same loop in C++, in one run (PYTHON=0 skips it).
python_json="$MAPLESS_BUILD/bench/python.json"
if [ "${PYTHON:-1}" != 0 ] && [ -f "$MAPLESS_BUILD/python/mapless/__init__.py" ]; then
  PYTHONPATH="$MAPLESS_BUILD/python" /usr/bin/python3 "$MAPLESS_ROOT/deploy/bench-python.py" "$python_json"
  echo "JSON: $python_json" >&2
else
  python_json="(skipped: PYTHON=0 or no Python module in this build)"
fi
echo
"$MAPLESS_BUILD/bin/mapless" bench targets --core "$out" --dds "$dds_json" --train "$train_json" --train-general "$general_json" --train-general-memory "$general_memory_json" --train-general-opening "$general_opening_json" --world "$world_json" --python "$python_json" \
  --dds-envs "${dds_json%dds.json}dds_envs.json" --train-inproc "$pair_inproc" --train-dds "$pair_dds" \
  --train-lag-inproc "$lag_inproc" --train-lag-dds "$lag_dds" --train-wide-inproc "$wide_inproc" --train-wide-dds "$wide_dds"
