#!/usr/bin/env bash
# Evaluates the shipped policies and the baselines, 50 episodes each (EPISODES=N to change), and
# regenerates docs/results/results.md and the results section of docs/evaluation.md from the
# measured rows, then the README's headline table from those rows (--headline: only that, from the
# rows already in docs/results/results.md). Nothing in those tables is typed by hand but the
# dissertation's own figures, quoted beside ours.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/sweeps/lib.sh"
out="$MAPLESS_ROOT/docs/results/results.md"

# The README's headline: per setting, the dissertation, the mapless policy (greedy) and the
# frontier explorer, taken from the rows of the full table.
headline() {
  awk -F'|' '
    function trim(s) { gsub(/^ +| +$/, "", s); return s }
    function cell(key,   v) {
      if (!(key in rate)) { print "results: no row \"" key "\" in docs/results/results.md" > "/dev/stderr"; exit 1 }
      v = rate[key]; sub(/ ±.*/, "", v)
      p = path[key]; sub(/ ±.*/, "", p)
      return v ", " p " m, " succ[key]
    }
    function line(setting, robots, diss, mapless, frontier) {
      printf "| %s | %s | %s | %s | %s |\n", setting, robots, diss, cell(mapless), cell(frontier)
    }
    NF >= 9 && $2 !~ /map|---/ {
      key = trim($2) "|" trim($3) "|" trim($4)
      rate[key] = trim($5); path[key] = trim($6); succ[key] = trim($7)
      next
    }
    FNR <= 2 { head = head (FNR == 2 ? " " : "") $0; next }
    END {
      print head
      print "Each cell: exploration rate, path length per robot, success rate (means); the full table, with"
      print "sampling and the random walk, is in [docs/evaluation.md](docs/evaluation.md#results)."
      print ""
      print "| setting | robots | dissertation | mapless (greedy) | frontier explorer (builds a map) |"
      print "|---|---|---|---|---|"
      line("simple maze", 1, "0.99, 2.49 m", "simple_maze (r 0.2 m)|1|mapless, greedy", "simple_maze (r 0.2 m)|1|frontier (Yamauchi)")
      line("simple room", 1, "0.98, 8.12 m", "simple_room (r 0.8 m)|1|mapless, greedy", "simple_room (r 0.8 m)|1|frontier (Yamauchi)")
      line("reference map", 1, "0.94, 24.88 m", "reference (r 2 m)|1|mapless, greedy", "reference (r 2 m)|1|frontier (Yamauchi)")
      line("test map 1, never trained on", 1, "0.82, 30.4 m", "test1, trained on reference + symmetries, egocentric|1|mapless, greedy", "test1|1|frontier (Yamauchi)")
      line("test map 2, never trained on", 1, "0.81, 28.9 m", "test2, trained on reference + symmetries, egocentric|1|mapless, greedy", "test2|1|frontier (Yamauchi)")
      line("reference map", 2, "0.89, 10.95 m", "reference (r 2 m), both robots learning|2|mapless, greedy", "reference (r 2 m), robot 0 fixed one-robot policy|2|frontier (Yamauchi)")
      line("dungeon test maps, never trained on", 1, "none", "dungeon/test, trained on dungeon/train|1|mapless, greedy", "dungeon/test, trained on dungeon/train|1|frontier (Yamauchi)")
    }' "$out" > "$MAPLESS_ROOT/docs/results/headline.md.tmp"
  sweep_publish headline "$MAPLESS_ROOT/docs/results/headline.md"
}
if [ "${1:-}" = --headline ]; then
  headline
  exit 0
fi

"$MAPLESS_ROOT/deploy/install-deps.sh"
mapless_build >/dev/null

M="$MAPLESS_BUILD/bin/mapless"
X="$MAPLESS_ROOT/deploy/experiments"
MAPS="$MAPLESS_ROOT/simulator/maps"
EPISODES="${EPISODES:-50}"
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
headline
