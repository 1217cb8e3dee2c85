#!/usr/bin/env bash
# Pictures of episodes (like the dissertation's figures 7.12 to 7.18), into docs/results/: the
# first episode of each setting below, rendered by `mapless eval --png` (obstacles, explored cells,
# each robot's path in its own colour, start and end marks, a scale bar).
# Usage: deploy/pictures.sh
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/sweeps/lib.sh"
"$MAPLESS_ROOT/deploy/install-deps.sh" >/dev/null
mapless_build >/dev/null
M="$MAPLESS_BUILD/bin/mapless"
X="$MAPLESS_ROOT/deploy/experiments"
R="$MAPLESS_ROOT/docs/results"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
abs() { sweep_experiment "$1" plain; }
# The live view's page in headless Chromium during a run (the README's screenshot).
MAPLESS_TEST_DOMAIN=${MAPLESS_TEST_DOMAIN:-60} "$MAPLESS_ROOT/tests/view/live_test.sh" "$MAPLESS_BUILD/bin" "$MAPLESS_ROOT" page \
  "$R/view_page.png" >&2
picture() {  # picture NAME CONFIG [EVAL ARGS...]
  local name="$1" cfg="$2"; shift 2
  "$M" eval --config "$cfg" --episodes 1 --png "$R/episode_$name.png" "$@" > "$work/$name.txt"
  grep -E '^\| [0-9.]+ \|' "$work/$name.txt" | awk -F'|' -v n="$name" '{ printf "  %s: exploration rate%s, path per robot%sm\n", n, $2, $4 }' >&2
}
abs "$X/reference_masked.pbtxt" > "$work/ref1.pbtxt"
picture reference_1robot "$work/ref1.pbtxt" --greedy
abs "$X/reference_2robots_both.pbtxt" > "$work/ref2.pbtxt"
picture reference_2robots "$work/ref2.pbtxt" --greedy
{ abs "$X/reference_2robots_both.pbtxt"; echo "comm { bernoulli { p: 1.0 } }"; } > "$work/ref2_lost.pbtxt"
picture reference_2robots_all_lost "$work/ref2_lost.pbtxt" --greedy
picture reference_2robots_frontier "$work/ref2.pbtxt" --baseline frontier
abs "$X/reference_general.pbtxt" > "$work/general.pbtxt"
picture test1_general "$work/general.pbtxt" --greedy --map "$MAPLESS_ROOT/simulator/maps/seed/test1.txt"
# The general explorer, the frontier explorer and the hand-made explorer, one robot, on a
# held-out building of 100 x 60 cells with the general sweep's budget (3,000 steps, 200 m): where
# their paths go.
abs "$X/general.pbtxt" | sweep_budget 3000 200 > "$work/general_large.pbtxt"
large="$MAPLESS_ROOT/simulator/maps/generated/test/large/corridors_100x60_100010.txt"
picture large_general "$work/general_large.pbtxt" --greedy --map "$large"
picture large_frontier "$work/general_large.pbtxt" --baseline frontier --map "$large"
# The hand-made explorer reading the memory of what was seen, on the same start and budget.
picture large_openings "$work/general_large.pbtxt" --baseline openings --map "$large"
echo "pictures: docs/results/episode_*.png" >&2
