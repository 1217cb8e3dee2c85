#!/usr/bin/env bash
# Installs what is missing, builds, runs every test through CTest, then the sanitizer and fuzz
# runs, then the aarch64 cross build of the agent and its tests under qemu-user.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
"$MAPLESS_ROOT/deploy/install-deps.sh"
mapless_build
cd "$MAPLESS_BUILD"
ctest --output-on-failure -j "$(nproc)" "$@"
# Sanitizers and fuzzing, on build trees of their own (see deploy/sanitize.sh).
MAPLESS_FUZZ_SECONDS="${MAPLESS_FUZZ_SECONDS:-15}" "$MAPLESS_ROOT/deploy/sanitize.sh"
# The agent for a 64-bit Arm board, cross-built, its tests run under qemu (deploy/build-aarch64.sh).
"$MAPLESS_ROOT/deploy/build-aarch64.sh" --test
