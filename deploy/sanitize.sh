#!/usr/bin/env bash
# Sanitizer and fuzz runs (part of deploy/test.sh):
#  1. clang with AddressSanitizer + UndefinedBehaviorSanitizer (and libFuzzer coverage): the unit
#     tests and the DDS sample-check tests, then every fuzz target for MAPLESS_FUZZ_SECONDS each;
#  2. ThreadSanitizer: the DDS participant and transport-loss tests, where Fast DDS's threads call into our code
#     (the transport-loss filter, listeners), the map cache's tests (worlds on several threads building
#     one map's cache), then the simulator, agents and trainer themselves, whose
#     samples are handled on Fast DDS's receive threads (tests/dds/tsan_processes_test.sh).
# Build trees: build-asan/ and build-tsan/ beside build/ (MAPLESS_BUILD's parent).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
base="$(dirname "$MAPLESS_BUILD")"
generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
jobs="$(nproc)"

asan="$base/build-asan"
if [ ! -f "$asan/CMakeCache.txt" ]; then
  CXX=clang++-14 cmake -S "$MAPLESS_ROOT" -B "$asan" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DMAPLESS_SANITIZE=address,undefined -DMAPLESS_FUZZ=ON > "$asan.configure.log" || { cat "$asan.configure.log"; exit 1; }
fi
cmake --build "$asan" -j "$jobs" --target mapless_unit_tests mapless_agent_tests mapless_dds_tests \
  fuzz_ascii_map fuzz_ros_map fuzz_experiment fuzz_checkpoint fuzz_samples
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd "$asan" && ctest --output-on-failure -j "$jobs" -L unit -R "." && ctest --output-on-failure -R "^Sample")
"$MAPLESS_ROOT/deploy/fuzz.sh" "$asan/bin" "${MAPLESS_FUZZ_SECONDS:-20}"

tsan="$base/build-tsan"
if [ ! -f "$tsan/CMakeCache.txt" ]; then
  CXX=clang++-14 cmake -S "$MAPLESS_ROOT" -B "$tsan" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DMAPLESS_SANITIZE=thread > "$tsan.configure.log" || { cat "$tsan.configure.log"; exit 1; }
fi
cmake --build "$tsan" -j "$jobs" --target mapless_dds_tests mapless_map_cache_tests mapless-sim mapless-agent mapless-trainer mapless-view
# Fast DDS is not instrumented: races inside it are its own; ours are reported.
export TSAN_OPTIONS="halt_on_error=1 suppressions=$MAPLESS_ROOT/tests/tsan.supp"
(cd "$tsan" && MAPLESS_TEST_DOMAIN=${MAPLESS_TSAN_DOMAIN:-40} ctest --output-on-failure -R "Profile|Participant|Sample|TransportLoss")
# Worlds on several threads building one map's cache tiles at once.
"$tsan/bin/mapless_map_cache_tests"
MAPLESS_TEST_DOMAIN=$((${MAPLESS_TSAN_DOMAIN:-40} + 1)) "$MAPLESS_ROOT/tests/dds/tsan_processes_test.sh" "$tsan/bin" "$MAPLESS_ROOT"
echo "sanitize: ASan+UBSan unit tests, fuzz targets, TSan DDS tests and TSan processes passed"
