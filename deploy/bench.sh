#!/usr/bin/env bash
# Builds and runs the benchmark suite; prints one table and writes JSON to build/bench/.
# Pass Google Benchmark options through, e.g. --benchmark_filter=WorldStep.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
"$MAPLESS_ROOT/deploy/install-deps.sh"
mapless_build >/dev/null
mkdir -p "$MAPLESS_BUILD/bench"
out="$MAPLESS_BUILD/bench/core.json"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1)" >&2
"$MAPLESS_BUILD/bin/mapless_core_bench" --benchmark_out="$out" --benchmark_out_format=json \
  --benchmark_repetitions="${REPETITIONS:-3}" --benchmark_report_aggregates_only=true "$@"
echo "JSON: $out" >&2
