#!/usr/bin/env bash
# The general explorer: the one shipped network of deploy/experiments/general.pbtxt (teams of any
# size) for teams of 1, 2, 4 and 8 robots on maps it was not trained on (dungeon/test, test1, test2,
# the 100 x 60 office, the held-out generated buildings) and on the reference map, beside the
# frontier, hand-made and random-walk baselines with the same starts and budgets; then success and path
# against the frontier explorer by building size, so that the method's limit shows; then the
# general explorer's targets beside what the run measured (with the simple maze's shipped policy
# against `mapless optimum`), each met or by how much missed.
# Collisions are counted apart: episodes in which a robot moved into an obstacle, and into another
# robot (an episode ends at its first collision).
# Writes docs/results/general.md and general_targets.md, and the sections of docs/experiments.md
# between the general and general-targets markers.
# Usage: deploy/sweeps/general.sh [EPISODES]   (default 50)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin general 50 "$@"
G="$MAPS/generated"

config() {  # config STEPS MAX_PATH_M > file: the general experiment with this budget, paths absolute
  sweep_experiment "$X/general.pbtxt" | sweep_budget "$1" "$2"
}

# row LABEL N MAP CFG: the general policy, frontier (its defaults: teammate avoidance and the utility
# discount), the hand-made map-free explorer and the random walk.
rows() {
  local label="$1" n="$2" map="$3" cfg="$4"
  echo "  $label, $n robot(s)" >&2
  "$M" eval --config "$cfg" --map "$map" --robots "$n" --episodes "$episodes" --greedy --split-collisions \
    --row "$label | $n | mapless general, greedy" --note ""
  "$M" eval --config "$cfg" --map "$map" --robots "$n" --episodes "$episodes" --baseline frontier --split-collisions \
    --row "$label | $n | frontier (Yamauchi)" --note ""
  "$M" eval --config "$cfg" --map "$map" --robots "$n" --episodes "$episodes" --baseline openings --split-collisions \
    --row "$label | $n | openings (map-free, hand-made)" --note ""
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
# The general explorer's targets beside what this sweep measured (the rows above, and the simple
# maze's shipped policy against `mapless optimum`): met, or by how much missed.
targets="$MAPLESS_ROOT/docs/results/general_targets.md"
maze_cfg="$work/maze.pbtxt"
sweep_experiment "$X/simple_maze.pbtxt" > "$maze_cfg"
"$M" eval --config "$maze_cfg" --episodes "$episodes" --greedy --json "$work/maze.json" > /dev/null
maze_m=$(jq -r '.path_length_m.mean' "$work/maze.json")
optimum_m=$("$M" optimum --config "$maze_cfg" | sed -n 's/.*: mean \([0-9.]*\) m .*/\1/p')
[ -n "$optimum_m" ] || { echo "general.sh: mapless optimum printed no mean path" >&2; exit 1; }
{
  echo "Measured by \`deploy/sweeps/general.sh $episodes\` on $(sweep_machine): the general explorer's targets beside"
  echo "what the run measured ($episodes episodes per row, rows of the whole table in docs/experiments.md; frontier"
  echo "on the same starts and budgets). Path ratio: path per robot over frontier's."
  echo
  echo "| setting | target | mapless | frontier (Yamauchi) | met |"
  echo "|---|---|---|---|---|"
  awk -F'|' -v maze_m="$maze_m" -v optimum_m="$optimum_m" -v episodes="$episodes" '
    function trim(s) { gsub(/^ +| +$/, "", s); return s }
    function num(s) { s = trim(s); sub(/ .*/, "", s); return s + 0 }
    function r2(x) { return sprintf("%.2f", x) }
    { key = trim($2) "/" trim($3); m = trim($4) }
    m == "mapless general, greedy" { ms[key] = num($7); mp[key] = num($6); mc[key] = num($8) + num($9) }
    m == "frontier (Yamauchi)" { fs[key] = num($7); fp[key] = num($6); fc[key] = num($8) + num($9) }
    # success >= s and path <= ratio x frontier
    function explore(label, key, s, ratio,   miss, q) {
      q = fp[key] > 0 ? mp[key] / fp[key] : 0
      miss = ""
      if (ms[key] < s) miss = "success " r2(s - ms[key]) " short"
      if (ratio > 0 && q > ratio) miss = miss (miss == "" ? "" : "; ") "path " r2(q) " x frontier, not " ratio
      printf "| %s | success >= %.2f%s | %s, %s m%s | %s, %s m | %s |\n", label, s, (ratio > 0 ? ", path <= " ratio " x frontier" : ""),
             r2(ms[key]), r2(mp[key]), (ratio > 0 ? " (" r2(q) " x frontier)" : ""), r2(fs[key]), r2(fp[key]),
             (miss == "" ? "yes" : "**no**: " miss)
    }
    function collide(label, key,   c) {
      c = mc[key]
      printf "| %s | <= 5 %% of episodes end in a collision | %d %% | %d %% | %s |\n", label, c * 100 + 0.5, fc[key] * 100 + 0.5,
             (c <= 0.05 ? "yes" : "**no**: " sprintf("%d", (c - 0.05) * 100 + 0.5) " points over")
    }
    END {
      explore("dungeon/test (32 maps), 1 robot", "dungeon/test (32 maps)/1", 0.97, 1.3)
      explore("test1, 1 robot", "test1/1", 0.97, 1.3)
      explore("test2, 1 robot", "test2/1", 0.97, 1.3)
      explore("held-out buildings of 100 x 60 to 120 x 80, 4 robots", "held-out buildings, large (20)/4", 0.90, 1.5)
      explore("office 100 x 60, 4 robots", "office 100 x 60/4", 0.90, 0)
      collide("reference, 8 robots", "reference/8")
      collide("dungeon/test, 8 robots", "dungeon/test (32 maps)/8")
      print "| one network for every team size 1-8 | yes | every mapless row above: deploy/policies/general/robot0.ckpt | - | yes |"
      limit = optimum_m * 1.03
      printf "| simple maze, its own shipped policy (`mapless optimum`: %s m) | path <= %s m (3 %% over the optimum) | %s m (%s x the optimum) | - | %s |\n",
             r2(optimum_m), r2(limit), r2(maze_m), r2(maze_m / optimum_m),
             (maze_m <= limit ? "yes" : "**no**: " r2(maze_m - limit) " m over")
    }
  ' "$out.tmp"
} > "$targets.tmp"
sweep_publish general "$out"
sweep_publish general-targets "$targets"
