#!/usr/bin/env bash
# Runs every libFuzzer target for a fixed time on its seed corpus (tests/fuzz/corpus/<target>).
# New inputs go to a scratch folder, not into the repository; a crash leaves its input in
# fuzz-artifacts/ of the current folder and fails the run.
# usage: deploy/fuzz.sh BIN_DIR [SECONDS_PER_TARGET]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$1"
seconds="${2:-20}"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
mkdir -p fuzz-artifacts
for t in fuzz_ascii_map fuzz_ros_map fuzz_experiment fuzz_checkpoint fuzz_samples; do
  mkdir -p "$scratch/$t"
  echo "fuzz: $t for ${seconds}s"
  "$bin/$t" -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="fuzz-artifacts/$t-" "$scratch/$t" "$root/tests/fuzz/corpus/$t" 2> "$scratch/$t.log" || {
    echo "fuzz: $t failed:"; tail -n 60 "$scratch/$t.log"; exit 1; }
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$scratch/$t.log" | tr '\n' ' '; echo
done
echo "fuzz: every target ran ${seconds}s without a crash"
