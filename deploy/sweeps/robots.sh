#!/usr/bin/env bash
# More robots: teams of 1, 2, 4 and 8 robots on the reference map, the
# dungeon test maps and a 100 x 60-cell office (simulator/maps/large/office_100x60.txt), each team
# beside the frontier and random-walk baselines on the same maps, starts and budget. Every robot of
# a team runs the same shipped policy: 1 robot the masked one-robot reference policy, 2 or more the
# listening two-robot one (reference_2robots_both, robot 1; the others' trajectories merged into
# its 50 points). On the office, teams of 4 and 8 also run the policies trained there for 4 robots
# (deploy/experiments/office_4robots.pbtxt; 8 robots: each of the 4 networks twice).
# In one process (`mapless eval`, the same system as over DDS: the parity tests).
# Writes docs/results/robots.md and the section of docs/experiments.md between the robots markers.
# Usage: deploy/sweeps/robots.sh [EPISODES]   (default 20)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin robots 20 "$@"
P="$MAPLESS_ROOT/deploy/policies"

config() {  # config N MAP STEPS MAX_PATH_M [POLICY_DIR] > file: POLICY_DIR's robot<i mod 4>.ckpt if given
  local n="$1" map="$2" steps="$3" path="$4" dir="${5:-}" policy
  policy="$P/reference_2robots_both/robot1.ckpt"
  [ "$n" -eq 1 ] && policy="$P/reference_masked/robot0.ckpt"
  cat <<CFG
name: "robots_$n"
map: "$map"
world {
  num_robots: $n
  exploration_radius_m: 2.0
  success_rate: 0.93
  max_episode_steps: $steps
  max_path_m: $path
}
reward { cooperative_individual {} }
exploration {
  trajectory_points: 50
  trajectory_method: DROP_RANDOM
  mask_collision_moves: true
}
seed: 1
CFG
  for ((i = 0; i < n; i++)); do
    [ -n "$dir" ] && policy="$dir/robot$((i % 4)).ckpt"
    echo "robot { policy: \"$policy\" }"
  done
}

{
  echo "Measured by \`deploy/sweeps/robots.sh $episodes\` ($episodes episodes per row, seed 1) on $(sweep_machine)."
  echo "Mean ± standard deviation over"
  echo "episodes; team exploration rate; path length per robot in metres; success = the team reached 93 % of"
  echo "the map; collisions = the episode ended in a collision. Budget per episode: reference and dungeon"
  echo "1,000 steps and 60 m per robot, office 3,000 steps and 200 m per robot."
  echo
  echo "| map | robots | method | exploration rate | path per robot (m) | success | collisions | note |"
  echo "|---|---|---|---|---|---|---|---|"
  for spec in "reference|$MAPS/seed/reference.txt|1000|60" "dungeon/test ($(ls "$MAPS"/dungeon/test/*.yaml | wc -l) maps)|$MAPS/dungeon/test|1000|60" \
              "office 100 x 60|$MAPS/large/office_100x60.txt|3000|200"; do
    IFS='|' read -r label map steps path <<< "$spec"
    for n in 1 2 4 8; do
      cfg="$work/robots_$n.pbtxt"
      config "$n" "$map" "$steps" "$path" > "$cfg"
      echo "  $label, $n robot(s)" >&2
      "$M" eval --config "$cfg" --episodes "$episodes" --greedy --row "$label | $n | mapless, greedy" --note ""
      "$M" eval --config "$cfg" --episodes "$episodes" --baseline frontier --row "$label | $n | frontier (Yamauchi)" --note ""
      "$M" eval --config "$cfg" --episodes "$episodes" --baseline random --row "$label | $n | random walk" --note ""
      if [[ "$label" == office* && "$n" -ge 4 ]]; then
        config "$n" "$map" "$steps" "$path" "$P/office_4robots" > "$cfg"
        "$M" eval --config "$cfg" --episodes "$episodes" --greedy --row "$label | $n | office-trained mapless (4 robots), greedy" \
          --note "office_4robots"
      fi
    done
  done
} > "$out.tmp"
sweep_publish robots "$out"
