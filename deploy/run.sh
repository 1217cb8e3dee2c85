#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the distributed demo: a simulator and
# two agent processes with the shipped reference-map policies over DDS (loopback UDP), 25 % of
# trajectory messages lost, progress while it runs, then the exploration rate and path lengths
# of each episode and a picture of the first one. Arguments go to `mapless launch`: for instance
# `--view 8765 --tick-ms 50` to watch it live (it prints the URL to open), `--mcap runs/demo/demo.mcap`
# to record it for Foxglove or Lichtblick.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
"$MAPLESS_ROOT/deploy/install-deps.sh"
mapless_build
"$MAPLESS_BUILD/bin/mapless" launch --config "$MAPLESS_ROOT/deploy/experiments/demo.pbtxt" --episodes 5 \
  --out "$MAPLESS_ROOT/runs/demo" "$@"
case " $* " in
  *" --view "* | *" --mcap "*) ;;
  *) echo "run.sh: to watch the demo live: deploy/run.sh --view 8765 --tick-ms 50 (then open http://127.0.0.1:8765/);" \
       "to record it: deploy/run.sh --mcap runs/demo/demo.mcap (docs/watching.md)" ;;
esac
