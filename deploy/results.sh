#!/usr/bin/env bash
# Evaluates the shipped policies and the baselines, 50 episodes each (EPISODES=N to change), and
# regenerates docs/results/results.md and the README's results section from the measured rows.
# Nothing in those tables is typed by hand but the dissertation's own figures, quoted beside ours.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/sweeps/lib.sh"
"$MAPLESS_ROOT/deploy/install-deps.sh"
mapless_build >/dev/null

M="$MAPLESS_BUILD/bin/mapless"
X="$MAPLESS_ROOT/deploy/experiments"
MAPS="$MAPLESS_ROOT/simulator/maps"
EPISODES="${EPISODES:-50}"
out="$MAPLESS_ROOT/docs/results/results.md"
mkdir -p "$(dirname "$out")"

row() {  # row LABEL NOTE EVAL-ARGS...
  local label="$1" note="$2"
  shift 2
  echo "  $label" >&2
  "$M" eval --episodes "$EPISODES" --row "$label" --note "$note" "$@"
}

# Four rows for one experiment on one map: the policy greedy and sampling, frontier, random walk.
four() {  # four MAP-LABEL ROBOTS CONFIG MAP-ARG NOTE-POLICY NOTE-RANDOM
  local label="$1" robots="$2" config="$3" map="$4" note="$5" note_rw="$6"
  local maparg=()
  [ -n "$map" ] && maparg=(--map "$map")
  row "$label | $robots | mapless, greedy" "$note" --config "$config" "${maparg[@]}" --greedy
  row "$label | $robots | mapless, sampling" "" --config "$config" "${maparg[@]}"
  row "$label | $robots | frontier (Yamauchi)" "" --config "$config" "${maparg[@]}" --baseline frontier
  row "$label | $robots | random walk" "$note_rw" --config "$config" "${maparg[@]}" --baseline random
}

{
  echo "Measured by \`deploy/results.sh\` ($EPISODES episodes each, seed of each experiment file) on $(nproc) cores of"
  echo "\"$(lscpu | sed -n 's/^Model name: *//p' | head -1)\", $(date -u +%Y-%m-%d)."
  echo "Mean ± standard deviation over episodes; path length per robot in metres; success = the episode"
  echo "reached the experiment's success rate; collisions = the episode ended in a collision."
  echo
  echo "| map | robots | method | exploration rate | path per robot (m) | success | collisions | dissertation |"
  echo "|---|---|---|---|---|---|---|---|"
  four "simple_maze (r 0.2 m)" 1 "$X/simple_maze.pbtxt" "" "0.99, 2.49 m" ""
  "$M" optimum --config "$X/simple_maze.pbtxt" --row "simple_maze (r 0.2 m) | 1 | optimum (exact search)" --note "the best possible on our map"
  four "simple_room (r 0.8 m)" 1 "$X/simple_room.pbtxt" "" "0.98, 8.12 m" ""
  four "reference (r 2 m)" 1 "$X/reference.pbtxt" "" "0.94, 24.88 m" "0.36 at 60 m"
  row "reference (r 2 m), collision moves masked | 1 | mapless, greedy" "" --config "$X/reference_masked.pbtxt" --greedy
  row "reference (r 2 m), collision moves masked | 1 | mapless, sampling" "" --config "$X/reference_masked.pbtxt"
  for t in test1 test2; do
    note=$([ $t = test1 ] && echo "0.82, 30.4 m" || echo "0.81, 28.9 m")
    row "$t, trained on reference | 1 | mapless, greedy" "$note" --config "$X/reference.pbtxt" --map "$MAPS/seed/$t.txt" --greedy
    row "$t, trained on reference | 1 | mapless, sampling" "" --config "$X/reference.pbtxt" --map "$MAPS/seed/$t.txt"
    row "$t, trained on reference + symmetries, egocentric | 1 | mapless, greedy" "" --config "$X/reference_general.pbtxt" --map "$MAPS/seed/$t.txt" --greedy
    row "$t, trained on reference + symmetries, egocentric | 1 | mapless, sampling" "" --config "$X/reference_general.pbtxt" --map "$MAPS/seed/$t.txt"
    row "$t | 1 | frontier (Yamauchi)" "" --config "$X/reference.pbtxt" --map "$MAPS/seed/$t.txt" --baseline frontier
  done
  row "reference, trained on reference + symmetries, egocentric | 1 | mapless, greedy" "" --config "$X/reference_general.pbtxt" --greedy
  four "reference (r 2 m), robot 0 fixed one-robot policy" 2 "$X/reference_2robots.pbtxt" "" "0.89, 10.95 m" ""
  row "reference (r 2 m), both robots learning | 2 | mapless, greedy" "" --config "$X/reference_2robots_both.pbtxt" --greedy
  row "reference (r 2 m), both robots learning | 2 | mapless, sampling" "" --config "$X/reference_2robots_both.pbtxt"
  four "dungeon/test, trained on dungeon/train" 1 "$X/dungeon.pbtxt" "$MAPS/dungeon/test" "none" ""
} > "$out.tmp"
sweep_publish results "$out"
