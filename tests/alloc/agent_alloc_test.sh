#!/usr/bin/env bash
# The agent process's decision loop allocates nothing of its own after start-up: a counted agent
# (malloc interposed, tests/support/counting_allocator.cpp) serves the 1-robot reference run and
# robot 1 of a 2-robot run with 25 % loss, the same driven by the map-free explorer (hand rule and
# learned choice of opening), a recurrent actor's 1-robot run, a point encoder's, and 2 robots whose
# policies read the memory of what was seen; after its first 200 decisions, no allocation in any of
# its threads (decisions are taken on Fast DDS's receive threads) comes from mapless code (nor from
# a library other than Fast DDS). What Fast DDS allocates receiving and writing is printed (it is
# the middleware's, not ours to remove).
set -euo pipefail
bin="$1"
src="$2"
work="$(mktemp -d)"
domain="${MAPLESS_TEST_DOMAIN:-43}"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; [ -n "${KEEP:-}" ] || rm -rf "$work"; }
trap cleanup EXIT
check() {  # check LOG LABEL
  local line
  line=$(grep "^agent process:" "$1" || true)
  [ -n "$line" ] || { echo "$2: no count from the counted agent:"; cat "$1"; exit 1; }
  echo "$2: $line"
  echo "$line" | grep -q " 0 own allocations," || { echo "$2: mapless code allocated in the decision loop"; exit 1; }
  echo "$line" | grep -q ", 0 in other libraries" || { echo "$2: another library allocated in the decision loop"; exit 1; }
  local n
  n=$(echo "$line" | sed -n 's/^agent process: \([0-9]*\) decisions.*/\1/p')
  [ "$n" -ge 500 ] || { echo "$2: only $n decisions counted"; exit 1; }
}
# 1 robot.
cfg="$src/deploy/experiments/reference.pbtxt"
"$bin/mapless_agent_counted" --config "$cfg" --domain "$domain" --robot-id 0 --greedy > "$work/one.log" 2>&1 & a=$!; pids+=($a)
timeout 120 "$bin/mapless-sim" --config "$cfg" --domain "$domain" --episodes 10 > "$work/sim1.log" 2>&1 || { cat "$work/sim1.log"; exit 1; }
wait "$a" || { echo "the counted agent failed:"; cat "$work/one.log"; exit 1; }
check "$work/one.log" "1 robot"
# 2 robots, 25 % loss in the communication module: robot 1 counted.
cfg="$src/tests/data/parity_2robots_loss25.pbtxt"
"$bin/mapless-agent" --config "$cfg" --domain "$domain" --robot-id 0 > "$work/a0.log" 2>&1 & pids+=($!)
"$bin/mapless_agent_counted" --config "$cfg" --domain "$domain" --robot-id 1 > "$work/two.log" 2>&1 & a=$!; pids+=($a)
timeout 120 "$bin/mapless-sim" --config "$cfg" --domain "$domain" --episodes 10 > "$work/sim2.log" 2>&1 || { cat "$work/sim2.log"; exit 1; }
wait "$a" || { echo "the counted agent failed:"; cat "$work/two.log"; exit 1; }
check "$work/two.log" "2 robots, 25 % loss"
# 2 robots driven by the hand-made map-free explorer, whose memories of what was seen travel in
# the trajectory samples through 25 % loss: robot 1 counted, with the hand rule and with a learned
# choice of opening (trained briefly here: what a decision costs does not depend on what it learned).
"$bin/mapless" train-openings --config "$cfg" --steps 512 --envs 2 --out "$work/choice.pbtxt" > "$work/choice.log" 2>&1 ||
  { cat "$work/choice.log"; exit 1; }
for choice in "" "--openings-policy $work/choice.pbtxt"; do
  # shellcheck disable=SC2086
  "$bin/mapless-agent" --config "$cfg" --domain "$domain" --robot-id 0 --baseline openings > "$work/o0.log" 2>&1 & pids+=($!)
  # shellcheck disable=SC2086
  "$bin/mapless_agent_counted" --config "$cfg" --domain "$domain" --robot-id 1 --baseline openings $choice > "$work/o1.log" 2>&1 & a=$!; pids+=($a)
  timeout 120 "$bin/mapless-sim" --config "$cfg" --domain "$domain" --episodes 20 > "$work/simo.log" 2>&1 || { cat "$work/simo.log"; exit 1; }
  wait "$a" || { echo "the counted agent failed:"; cat "$work/o1.log"; exit 1; }
  check "$work/o1.log" "openings explorer${choice:+, learned choice}, 2 robots, 25 % loss"
done
# 1 robot with a recurrent actor (a GRU core of 16, fine-tuned briefly from the reference policy):
# the core's state and its scratch are sized once too.
sed -e 's|"\.\./\.\./|"'"$src"'/|g' -e 's|"\.\./policies|"'"$src"'/deploy/policies|g' -e 's|^\( *\)policy: \(.*\)|\1init: \2|' \
  "$src/deploy/experiments/reference.pbtxt" > "$work/recurrent.pbtxt"
printf 'ppo { network { gru_hidden: 16 } }\n' >> "$work/recurrent.pbtxt"
"$bin/mapless" train --config "$work/recurrent.pbtxt" --steps 4096 --out "$work/rec" > "$work/train.log" 2>&1 || { cat "$work/train.log"; exit 1; }
cfg="$src/deploy/experiments/reference.pbtxt"
"$bin/mapless_agent_counted" --config "$cfg" --domain "$domain" --robot-id 0 --greedy --policy "$work/rec/robot0.ckpt" \
  > "$work/rec.log" 2>&1 & a=$!; pids+=($a)
timeout 120 "$bin/mapless-sim" --config "$cfg" --domain "$domain" --episodes 10 > "$work/sim3.log" 2>&1 || { cat "$work/sim3.log"; exit 1; }
wait "$a" || { echo "the counted agent failed:"; cat "$work/rec.log"; exit 1; }
check "$work/rec.log" "1 robot, recurrent actor"
# The same with a point encoder of 8 (its caches are sized once too).
sed -e 's|gru_hidden: 16|point_features: 8|' "$work/recurrent.pbtxt" > "$work/points.pbtxt"
grep -q "point_features: 8" "$work/points.pbtxt" || { echo "no point encoder in the experiment"; exit 1; }
"$bin/mapless" train --config "$work/points.pbtxt" --steps 4096 --out "$work/pts" > "$work/train.log" 2>&1 || { cat "$work/train.log"; exit 1; }
"$bin/mapless_agent_counted" --config "$cfg" --domain "$domain" --robot-id 0 --greedy --policy "$work/pts/robot0.ckpt" \
  > "$work/pts.log" 2>&1 & a=$!; pids+=($a)
timeout 120 "$bin/mapless-sim" --config "$cfg" --domain "$domain" --episodes 10 > "$work/sim4.log" 2>&1 || { cat "$work/sim4.log"; exit 1; }
wait "$a" || { echo "the counted agent failed:"; cat "$work/pts.log"; exit 1; }
check "$work/pts.log" "1 robot, point encoder"
# Two robots trained briefly here on experiment CFG (into DIR), run over DDS for EPISODES episodes
# with robot 1 counted.
two_trained_robots() {  # two_trained_robots CFG DIR EPISODES LABEL
  local cfg="$1" dir="$work/$2"
  "$bin/mapless" train --config "$cfg" --out "$dir" > "$work/train.log" 2>&1 || { cat "$work/train.log"; exit 1; }
  "$bin/mapless-agent" --config "$cfg" --domain "$domain" --robot-id 0 --policy "$dir/robot0.ckpt" > "$dir.0.log" 2>&1 & pids+=($!)
  "$bin/mapless_agent_counted" --config "$cfg" --domain "$domain" --robot-id 1 --policy "$dir/robot1.ckpt" \
    > "$dir.log" 2>&1 & a=$!; pids+=($a)
  timeout 120 "$bin/mapless-sim" --config "$cfg" --domain "$domain" --episodes "$3" > "$dir.sim.log" 2>&1 || { cat "$dir.sim.log"; exit 1; }
  wait "$a" || { echo "the counted agent failed:"; cat "$dir.log"; exit 1; }
  check "$dir.log" "$4"
}
# Policies that read the memory of what was seen (its nearest openings and viewpoints end the
# state), 25 % loss.
two_trained_robots "$src/tests/data/memory_policy.pbtxt" mem 8 "2 robots, policies that read the memory, 25 % loss"
# The same with the opening action (its steps handed to each robot's own explorer).
two_trained_robots "$src/tests/data/opening_action_policy.pbtxt" opa 16 "2 robots, policies with the opening action, 25 % loss"
echo "allocations: the decision loop of mapless-agent allocates nothing of its own after start-up"
