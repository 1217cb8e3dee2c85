#!/usr/bin/env bash
# The match: how a team explores when its messages are lost, strategy by strategy, on the same
# starts and under the same loss models: the mapless general explorer (deploy/experiments/general.pbtxt,
# greedy; it sends its trajectory), frontier with one shared grid (free and never lost: what every
# table before 2026-12-24 compared with), frontier robots that keep their own grids and send their
# scans through the communication module (`--frontier-maps sent`, history 2, a keyframe every 50
# ticks), frontier robots that share nothing but what avoidance hears (`--frontier-maps own`), and
# the hand-made map-free explorer (`--baseline openings`), whose memory's messages go through the
# same loss as its trajectory.
# Every frontier team shares out its frontiers by the utility discount and avoids its teammates'
# last heard positions. 2, 4 and 8 robots on dungeon/test, the 100 x 60 office and the held-out
# large buildings; Bernoulli loss 0 to 90 %, one burst setting (Gilbert-Elliott, 0.05 to bad, 0.3
# back, all lost while bad: 14 % on average, in bursts) and one range limit (5 m).
# Columns: exploration rate, path per robot, success, collisions (walls, robots), the makespan (ticks
# to finish, over the successful episodes), bytes a robot sent a tick (trajectory and map updates).
# Writes docs/results/strategies.md and the section of docs/experiments.md between the strategies
# markers; deploy/plots.sh draws docs/results/strategies.png from it.
# Usage: deploy/sweeps/strategies.sh [EPISODES]   (default 50)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin strategies 50 "$@"
sweep_experiment "$X/general.pbtxt" | sweep_budget 1000 60 > "$work/small.pbtxt"
sweep_experiment "$X/general.pbtxt" | sweep_budget 3000 200 > "$work/large.pbtxt"
# comm settings: LABEL|comm block
losses=("0 %|" "25 %|comm { bernoulli { p: 0.25 } }" "50 %|comm { bernoulli { p: 0.5 } }"
        "75 %|comm { bernoulli { p: 0.75 } }" "90 %|comm { bernoulli { p: 0.9 } }"
        "bursts (14 %)|comm { gilbert_elliott { p_good_to_bad: 0.05 p_bad_to_good: 0.3 loss_bad: 1 } }"
        "range 5 m|comm { max_range_m: 5 }")
row() {  # row JSON MAP N LOSS STRATEGY
  jq -r --arg m "$2" --arg n "$3" --arg l "$4" --arg s "$5" '"| \($m) | \($n) | \($l) | \($s) | \(.exploration_rate.mean * 1000 | round / 1000) | \(.path_length_m.mean * 100 | round / 100) | \(.success_rate * 100 | round / 100) | \(.wall_collision_rate * 100 | round / 100) | \(.robot_collision_rate * 100 | round / 100) | \(if .success_rate > 0 then (.makespan_steps.mean | round) else "-" end) | \(.message_bytes_per_robot_per_tick + (.map_bytes_per_robot_per_tick // 0) | round) |"' "$1"
}
{
  echo "Measured by \`deploy/sweeps/strategies.sh $episodes\` ($episodes episodes per row, seed 1, the same starts for every"
  echo "strategy) on $(sweep_machine). Budgets as in the general explorer's table (dungeon/test 1,000 steps and 60 m"
  echo "per robot; the office and the large buildings 3,000 steps and 200 m). Walls, robots: shares of episodes"
  echo "that ended with a robot moving into an obstacle, into another robot. Makespan: ticks to finish, over"
  echo "the successful episodes. Bytes: what a robot sent a tick, mean (its trajectory, 400 B, for frontier"
  echo "robots sending maps their updates, for the openings explorer its memory's message); the shared grid's"
  echo "cost is not counted, it is free."
  echo
  echo "| map | robots | loss | strategy | exploration rate | path per robot (m) | success | walls | robots | makespan | bytes a robot sent a tick |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
  for spec in "dungeon/test (32 maps)|$MAPS/dungeon/test|small" "office 100 x 60|$MAPS/large/office_100x60.txt|large" \
              "held-out buildings, large (20)|$MAPS/generated/test/large|large"; do
    IFS='|' read -r label map budget <<< "$spec"
    for n in 2 4 8; do
      for l in "${losses[@]}"; do
        IFS='|' read -r loss block <<< "$l"
        echo "  $label, $n robots, loss $loss" >&2
        { cat "$work/$budget.pbtxt"; echo "$block"; } > "$work/x.pbtxt"
        run() { "$M" eval --config "$work/x.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --json "$work/e.json" "$@" > /dev/null; }
        run --greedy && row "$work/e.json" "$label" "$n" "$loss" "mapless general"
        run --baseline frontier --frontier-maps shared && row "$work/e.json" "$label" "$n" "$loss" "frontier, one shared grid"
        run --baseline frontier --frontier-maps sent && row "$work/e.json" "$label" "$n" "$loss" "frontier, maps sent"
        run --baseline frontier --frontier-maps own && row "$work/e.json" "$label" "$n" "$loss" "frontier, nothing shared"
        run --baseline openings && row "$work/e.json" "$label" "$n" "$loss" "openings, memory sent"
      done
    done
  done
} > "$out.tmp"
sweep_publish strategies "$out"
