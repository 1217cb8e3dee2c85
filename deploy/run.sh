#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs. For now: a random-walk episode on the
# reference map in one process, printing its exploration rate and path length.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
"$MAPLESS_ROOT/deploy/install-deps.sh"
mapless_build
"$MAPLESS_BUILD/bin/mapless" random-walk --config "$MAPLESS_ROOT/deploy/experiments/reference.pbtxt" "$@"
