#!/usr/bin/env bash
# The general explorer: the one shipped network of deploy/experiments/general.pbtxt (teams of any
# size) for teams of 1, 2, 4 and 8 robots on maps it was not trained on (dungeon/test, test1, test2,
# the 100 x 60 office, the held-out generated buildings) and on the reference map, beside the
# frontier and random-walk baselines with the same starts and budgets; then success and path
# against the frontier explorer by building size, so that the method's limit shows.
# Collisions are counted apart: episodes in which a robot moved into an obstacle, and into another
# robot (an episode ends at its first collision).
# Writes docs/results/general.md and the sections of the README and docs/experiments.md between
# the general markers.
# Usage: deploy/sweeps/general.sh [EPISODES]   (default 50)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin general 50 "$@"
G="$MAPS/generated"

config() {  # config STEPS MAX_PATH_M > file: the general experiment with this budget, paths absolute
  sweep_experiment "$X/general.pbtxt" | sed -e "s|max_episode_steps: 3000|max_episode_steps: $1\n  max_path_m: $2|"
}

# row LABEL N MAP CFG: the general policy, frontier and the random walk.
rows() {
  local label="$1" n="$2" map="$3" cfg="$4"
  echo "  $label, $n robot(s)" >&2
  "$M" eval --config "$cfg" --map "$map" --robots "$n" --episodes "$episodes" --greedy --split-collisions \
    --row "$label | $n | mapless general, greedy" --note ""
  "$M" eval --config "$cfg" --map "$map" --robots "$n" --episodes "$episodes" --baseline frontier --split-collisions \
    --row "$label | $n | frontier (Yamauchi)" --note ""
  "$M" eval --config "$cfg" --map "$map" --robots "$n" --episodes "$episodes" --baseline random --split-collisions \
    --row "$label | $n | random walk" --note ""
}

config 1000 60 > "$work/small.pbtxt"
config 2000 120 > "$work/medium.pbtxt"
config 3000 200 > "$work/large.pbtxt"
{
  echo "Measured by \`deploy/sweeps/general.sh $episodes\` ($episodes episodes per row, seed 1) on $(sweep_machine)."
  echo "One network for every team size ($(grep -m1 -o 'total_steps: [0-9]*' "$X/general.pbtxt" | cut -d' ' -f2) env steps of"
  echo "training, \`deploy/experiments/general.pbtxt\`), greedy. Budgets per episode: 40 x 25 and 40 x 30 maps"
  echo "1,000 steps and 60 m per robot; held-out small buildings (40 x 30 to 80 x 50) 2,000 steps and 120 m;"
  echo "the office and the held-out large buildings (100 x 60 to 120 x 80) 3,000 steps and 200 m."
  echo "Rate: the team's exploration rate; path per robot in metres (mean ± std over episodes);"
  echo "success: the team reached 93 % of the map; walls, robots: shares of episodes that ended with a robot"
  echo "moving into an obstacle, into another robot."
  echo
  echo "| map | robots | method | exploration rate | path per robot (m) | success | walls | robots | note |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for spec in "dungeon/test (32 maps)|$MAPS/dungeon/test|small" "test1|$MAPS/seed/test1.txt|small" \
              "test2|$MAPS/seed/test2.txt|small" "reference|$MAPS/seed/reference.txt|small" \
              "office 100 x 60|$MAPS/large/office_100x60.txt|large" \
              "held-out buildings, small (20)|$G/test/small|medium" "held-out buildings, large (20)|$G/test/large|large"; do
    IFS='|' read -r label map budget <<< "$spec"
    for n in 1 2 4 8; do rows "$label" "$n" "$map" "$work/$budget.pbtxt"; done
  done
  echo
  echo "By building size: 10 generated buildings of each size (rooms, corridors and halls in turn, seeds"
  echo "300000 and up, never trained on), 3,000 steps and 200 m per robot up to 120 x 80, 6,000 steps and 400 m"
  echo "beyond (the training buildings stop at 120 x 80). Path ratio: mapless's path per robot over"
  echo "frontier's, on the same starts."
  echo
  echo "| building (cells) | robots | mapless success | frontier success | mapless path (m) | frontier path (m) | path ratio |"
  echo "|---|---|---|---|---|---|---|"
  config 6000 400 > "$work/huge.pbtxt"
  kinds=(rooms corridors hall)
  for size in 40x30 60x40 80x50 100x60 120x80 160x100 200x120; do
    dir="$work/size_$size"
    for i in $(seq 0 9); do
      "$M" generate-maps --kind "${kinds[i % 3]}" --size "$size" --seed $((300000 + i)) --out "$dir" > /dev/null
    done
    cfg="$work/large.pbtxt"
    [ "${size%x*}" -gt 120 ] && cfg="$work/huge.pbtxt"
    for n in 1 4; do
      echo "  size $size, $n robot(s)" >&2
      "$M" eval --config "$cfg" --map "$dir" --robots "$n" --episodes "$episodes" --greedy --json "$work/m.json" > /dev/null
      "$M" eval --config "$cfg" --map "$dir" --robots "$n" --episodes "$episodes" --baseline frontier --json "$work/f.json" > /dev/null
      jq -rn --slurpfile m "$work/m.json" --slurpfile f "$work/f.json" --arg size "${size/x/ x }" --arg n "$n" \
        '"| \($size) | \($n) | \($m[0].success_rate * 100 | round / 100) | \($f[0].success_rate * 100 | round / 100) | \($m[0].path_length_m.mean * 100 | round / 100) | \($f[0].path_length_m.mean * 100 | round / 100) | \(if $f[0].path_length_m.mean > 0 then ($m[0].path_length_m.mean / $f[0].path_length_m.mean * 100 | round / 100) else "-" end) |"'
    done
  done
} > "$out.tmp"
# The README's rows: the settings of the general explorer's targets, mapless beside frontier.
head="$MAPLESS_ROOT/docs/results/general_headline.md"
{
  echo "Measured by \`deploy/sweeps/general.sh $episodes\` on $(sweep_machine); the whole table, with the random walk"
  echo "and every team size, is in [docs/experiments.md](docs/experiments.md#the-general-explorer-one-network-for-unseen-buildings-and-any-team-size)."
  echo
  echo "| map | robots | method | exploration rate | path per robot (m) | success | walls | robots | note |"
  echo "|---|---|---|---|---|---|---|---|---|"
  awk -F'|' '
    function trim(s) { gsub(/^ +| +$/, "", s); return s }
    { key = trim($2) "/" trim($3); m = trim($4) }
    (key == "dungeon/test (32 maps)/1" || key == "test1/1" || key == "test2/1" || key == "held-out buildings, large (20)/4" ||
     key == "office 100 x 60/4" || key == "reference/8" || key == "dungeon/test (32 maps)/8") &&
    (m == "mapless general, greedy" || m == "frontier (Yamauchi)") { print }
  ' "$out.tmp"
} > "$head.tmp"
sweep_publish general "$out"
sweep_publish general-headline "$head"
