#!/usr/bin/env bash
# A mapless agent driving a ROS 2 robot: `mapless-agent --ros2` against a robot played on Cyclone
# DDS with ROS 2's type names and QoS (tests/interop/ros2_robot.c). The robot's world mirrors
# mapless's laser (`mapless export-scans`) and starts where episode 0 of `mapless eval` starts;
# the agent, greedy, must make that episode's moves, one for one, taking the laser from rt/NS/scan
# and the odometry from rt/NS/odom: once with goal poses on rt/NS/goal_pose, once with velocity
# commands on rt/NS/cmd_vel.
# Usage: ros2_test.sh BIN SRC ROBOT
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../dds/lib.sh" "$@"
robot=$3
cfg="$src/tests/data/ros2_reference.pbtxt"
export CYCLONEDDS_URI="file://$src/tests/interop/cyclone.xml"
fail() {
  echo "ros2: $1"
  tail -n 20 "$work"/*.log
  exit 1
}
"$bin/mapless" eval --config "$cfg" --episodes 1 --greedy --records "$work/eval" > "$work/eval.log" 2>&1 || fail "mapless eval failed"
record="$work/eval/episode_0.pbtxt"
moves=$(grep -c '^step {' "$record")
start=($(grep '^start_cell_xy:' "$record" | awk '{print $2}'))
"$bin/mapless" export-scans --config "$cfg" --out "$work/scans.bin" > "$work/export.log" 2>&1 || fail "mapless export-scans failed"
run() {  # run MODE NAMESPACE AGENT_FLAGS...
  local mode=$1 ns=$2
  shift 2
  "$robot" "$domain" "$ns" "$work/scans.bin" "${start[0]}" "${start[1]}" "$moves" "$mode" "$work/$mode.jsonl" > "$work/robot_$mode.log" 2>&1 &
  local r=$!
  pids+=($r)
  timeout 120 "$bin/mapless-agent" --config "$cfg" --domain "$domain" --robot-id 0 --ros2 --greedy --steps "$moves" "$@" \
    > "$work/agent_$mode.log" 2>&1 || fail "mapless-agent --ros2 $* failed"
  wait "$r" || fail "the ROS 2 robot ($mode) failed"
  grep "driving a ROS 2 robot" "$work/agent_$mode.log"
  grep "goals reached" "$work/agent_$mode.log"
  node "$src/tests/node/ros2_check.js" "$work/$mode.jsonl" "$record" "$mode" || fail "the moves differ"
}
run goal robot0 --namespace robot0
run cmd_vel "" --cmd-vel
echo "ros2: a ROS 2 robot on Cyclone DDS made the $moves moves of the in-process episode, with goal poses and with velocity commands"
