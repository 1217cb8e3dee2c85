#!/usr/bin/env bash
# A mapless agent driving a ROS 2 robot: `mapless-agent --ros2` against a robot played on Cyclone
# DDS with ROS 2's type names and QoS (tests/interop/ros2_robot.c). The robot's world mirrors
# mapless's laser (`mapless export-scans`) and starts where episode 0 of `mapless eval` starts;
# the agent, greedy, must make that episode's moves, one for one, taking the laser from rt/NS/scan
# and the odometry from rt/NS/odom: once with goal poses on rt/NS/goal_pose, once with velocity
# commands on rt/NS/cmd_vel. Then the robot carries a 270-degree lidar of 1081 rays instead: the
# agent resamples it, walks now and then into walls behind it that it cannot see, waits out those
# goals and goes on; its moves, stepped through mapless's world (`mapless replay`), say what it
# explored (LIDAR_MOVES of them, 60 by default). A recurrent actor and the hand-made explorer
# make their in-process episodes' moves too.
# Usage: [LIDAR_MOVES=N] ros2_test.sh BIN SRC ROBOT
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
drive() {  # drive CONFIG MODE LASER MOVES NAMESPACE AGENT_FLAGS...: the robot and the agent, until MOVES moves
  local config=$1 mode=$2 laser=$3 n=$4 ns=$5
  shift 5
  "$robot" "$domain" "$ns" "$work/scans.bin" "${start[0]}" "${start[1]}" "$n" "$mode" "$work/$mode-$laser.jsonl" "$laser" \
    > "$work/robot_$mode-$laser.log" 2>&1 &
  local r=$!
  pids+=($r)
  timeout 120 "$bin/mapless-agent" --config "$config" --domain "$domain" --robot-id 0 --ros2 --greedy --steps "$n" "$@" \
    > "$work/agent_$mode-$laser.log" 2>&1 || fail "mapless-agent --ros2 $* failed"
  wait "$r" || fail "the ROS 2 robot ($mode, $laser) failed"
  grep "driving a ROS 2 robot" "$work/agent_$mode-$laser.log"
  grep "goals reached" "$work/agent_$mode-$laser.log"
}
drive "$cfg" goal mirror "$moves" robot0 --namespace robot0
node "$src/tests/node/ros2_check.js" "$work/goal-mirror.jsonl" "$record" goal || fail "the moves differ"
drive "$cfg" cmd_vel mirror "$moves" "" --cmd-vel
node "$src/tests/node/ros2_check.js" "$work/cmd_vel-mirror.jsonl" "$record" cmd_vel || fail "the moves differ"
# A laser that does not mirror ours: every move into a wall is a goal the agent waits out (here
# for 300 ms: the same experiment with a shorter goal timeout).
sed -e "s|\"\.\./\.\./|\"$src/|g" -e 's/goal_timeout_ms: [0-9]*/goal_timeout_ms: 300/' "$cfg" > "$work/short_timeout.pbtxt"
lidar_moves=${LIDAR_MOVES:-60}
drive "$work/short_timeout.pbtxt" goal lidar270 "$lidar_moves" robot0 --namespace robot0
blocked=$(grep -c '"blocked":true' "$work/goal-lidar270.jsonl" || true)
grep -q "$lidar_moves moves, $((lidar_moves - blocked)) goals reached, $blocked timed out" "$work/agent_goal-lidar270.log" ||
  fail "the agent's goals reached and timed out do not match the $blocked moves into walls"
sed -E 's/.*"move":([0-9]).*"blocked":(true|false).*/\1 \2/' "$work/goal-lidar270.jsonl" | awk '{print ($2 == "true") ? "stay" : $1}' \
  > "$work/lidar270.moves"
"$bin/mapless" replay --config "$cfg" --start "${start[0]}" "${start[1]}" --moves "$work/lidar270.moves" || fail "the moves do not replay"
# A recurrent actor (a GRU core of 16, fine-tuned briefly from the reference policy): the agent
# carries the core's state from one goal to the next, and makes the in-process episode's moves.
sed -e "s|\"\.\./\.\./|\"$src/|g" -e 's|^\( *\)policy: \(.*\)|\1init: \2|' "$cfg" > "$work/recurrent.pbtxt"
printf 'ppo { network { gru_hidden: 16 } }\n' >> "$work/recurrent.pbtxt"
"$bin/mapless" train --config "$work/recurrent.pbtxt" --steps 4096 --out "$work/rec" > "$work/train.log" 2>&1 || fail "training the recurrent actor failed"
"$bin/mapless" eval --config "$cfg" --policy 0="$work/rec/robot0.ckpt" --episodes 1 --greedy --records "$work/rec_eval" \
  > "$work/rec_eval.log" 2>&1 || fail "mapless eval of the recurrent actor failed"
rec_record="$work/rec_eval/episode_0.pbtxt"
rec_moves=$(grep -c '^step {' "$rec_record")
[ "$(grep '^start_cell_xy:' "$rec_record" | awk '{print $2}' | tr '\n' ' ')" = "${start[0]} ${start[1]} " ] ||
  fail "the recurrent actor's episode starts elsewhere"
drive "$cfg" goal mirror "$rec_moves" robot0 --namespace robot0 --policy "$work/rec/robot0.ckpt"
node "$src/tests/node/ros2_check.js" "$work/goal-mirror.jsonl" "$rec_record" goal || fail "the recurrent actor's moves differ"
# The hand-made map-free explorer (--baseline openings, its memory of what was seen built from the
# ROS 2 laser) makes the moves of its in-process episode too.
"$bin/mapless" eval --config "$cfg" --baseline openings --episodes 1 --records "$work/op_eval" > "$work/op_eval.log" 2>&1 ||
  fail "mapless eval --baseline openings failed"
op_record="$work/op_eval/episode_0.pbtxt"
op_moves=$(grep -c '^step {' "$op_record")
drive "$cfg" goal mirror "$op_moves" robot0 --namespace robot0 --baseline openings
node "$src/tests/node/ros2_check.js" "$work/goal-mirror.jsonl" "$op_record" goal || fail "the hand-made explorer's moves differ"
echo "ros2: a ROS 2 robot on Cyclone DDS made the $moves moves of the in-process episode, with goal poses and with velocity commands, the $rec_moves of a recurrent actor's and the $op_moves of the hand-made explorer's"
