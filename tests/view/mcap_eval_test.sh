#!/usr/bin/env bash
# `mapless eval --mcap` read by a reader we did not write: @mcap/core's indexed reader opens the
# file, every message decodes with its channel's schema (protobufjs from the file's
# FileDescriptorSet), the robots' cells match the episode records, and a truncated copy is refused.
# Usage: mcap_eval_test.sh BIN SRC OUT
set -euo pipefail
bin=$1 src=$2 out=$3
rm -rf "$out" && mkdir -p "$out"
"$bin/mapless" eval --config "$src/deploy/experiments/reference_2robots_both.pbtxt" --episodes 3 \
  --records "$out/records" --mcap "$out/eval.mcap"
test ! -e "$out/eval.mcap.partial" || { echo "a .partial file was left behind"; exit 1; }
node "$src/tests/node/mcap_check.js" "$out/eval.mcap" "$out/records"
