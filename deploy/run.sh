#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the distributed demo: a simulator and
# two agent processes with the shipped reference-map policies over DDS (loopback UDP), 25 % of
# trajectory messages lost, progress while it runs, then the exploration rate and path lengths
# of each episode and a picture of the first one. Arguments go to `mapless launch`.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
"$MAPLESS_ROOT/deploy/install-deps.sh"
mapless_build
"$MAPLESS_BUILD/bin/mapless" launch --config "$MAPLESS_ROOT/deploy/experiments/demo.pbtxt" --episodes 5 \
  --out "$MAPLESS_ROOT/runs/demo" "$@"
