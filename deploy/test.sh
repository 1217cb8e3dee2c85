#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test through CTest.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
"$MAPLESS_ROOT/deploy/install-deps.sh"
mapless_build
cd "$MAPLESS_BUILD"
ctest --output-on-failure -j "$(nproc)" "$@"
