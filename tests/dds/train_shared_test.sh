#!/usr/bin/env bash
# Distributed training of one shared network (team.share_policy): a simulator, two agents and the
# trainer as processes over DDS. Both robots' returns rise, the trainer writes one checkpoint
# (robot0.ckpt), and that network then runs a team of three in one process. With "central" as the
# third argument, with a centralised critic (team.centralized_critic): the simulator's team state
# reaches the trainer through the agents' rollouts, and the checkpoint's critic takes the state
# and kTeamStateFeatures (5) more inputs while its actor takes the state alone (read by protoc).
# With "lag", train.policy_lag 1 (3 environments per agent): the agents act on while the trainer
# updates (each takes decisions with the weights before its round's), and returns still rise.
# Without it, no agent ever does.
# With "recurrent", a recurrent actor (a GRU core of 8 states; 3 environments per agent, so that
# the trainer pools sequences of two robots and three environments): the agents carry the core's
# state and send it with their rollouts, the trainer replays those sequences into the agents'
# log-probabilities (to 1e-3), the checkpoint holds the trained core, and it runs in one process.
# With "points", an actor with a point encoder (ppo.network.point_features 4): the trainer's policy
# updates carry the encoder's weights, the agents' log-probabilities are the learner's (to 1e-3; an
# encoder left at its first weights would not be), and the checkpoint holds the trained encoder.
# With "late", the same with a simulator deadline of 1 ms: actions come late, the simulator moves
# on without them, and the agents drop those transitions (the feedback says the robot stayed) and
# undo their decision's step of the core; the replay must still match (without the undo: 0.31).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
cfg="$src/tests/data/train_shared_room.pbtxt"
launch_args=()
# variant NAME SED_EXPRESSION MUST_CONTAIN: the experiment changed by the expression (its paths made
# absolute) as $work/NAME.pbtxt, which must then contain MUST_CONTAIN; cfg becomes it.
variant() {
  sed -e "$2" -e 's|"\.\./\.\./|"'"$src"'/|' "$cfg" > "$work/$1.pbtxt"
  grep -q "$3" "$work/$1.pbtxt" || { echo "no $3 in the $1 experiment"; exit 1; }
  cfg="$work/$1.pbtxt"
}
case "${3:-}" in
  recurrent | late)
    variant recurrent 's|  network { hidden: 32 hidden: 32 }|  network { hidden: 32 hidden: 32 gru_hidden: 8 }|' "gru_hidden: 8"
    launch_args=(--envs 3)
    [ "$3" = late ] && launch_args+=(--deadline-ms 1) ;;
  points)
    variant points 's|  network { hidden: 32 hidden: 32 }|  network { hidden: 32 hidden: 32 point_features: 4 }|' "point_features: 4" ;;
  lag)
    # train.policy_lag 1: the agents act on with the weights they have while the trainer updates.
    variant lag 's|^train {|train {\n  policy_lag: 1|' "policy_lag: 1"
    launch_args=(--envs 3) ;;
  central)
    variant central 's|^team { share_policy: true }|team { share_policy: true centralized_critic: true }|' \
      "centralized_critic: true" ;;
esac
"$bin/mapless" launch --domain "$domain" --config "$cfg" --train "${launch_args[@]}" --out "$work/run" > "$work/out.txt" 2> "$work/err.txt" || {
  echo "mapless launch --train failed:"; cat "$work/err.txt"; tail -n 20 "$work/run/"*.log; exit 1; }
cat "$work/out.txt"
for r in 0 1; do return_rose "$work/out.txt" "$r"; done
[ -s "$work/run/robot0.ckpt" ] || { echo "no checkpoint robot0.ckpt"; exit 1; }
[ ! -e "$work/run/robot1.ckpt" ] || { echo "a shared network wrote a second checkpoint"; exit 1; }
"$bin/mapless" eval --config "$cfg" --robots 3 --episodes 3 --policy 0="$work/run/robot0.ckpt" > "$work/eval.txt"
grep -q "3 robot(s), 3 episodes" "$work/eval.txt" || { cat "$work/eval.txt"; exit 1; }
if [ "${3:-}" = central ]; then
  protoc --decode=mapless.checkpoint.Checkpoint -I"$src/idl" "$src/idl/mapless_checkpoint.proto" < "$work/run/robot0.ckpt" \
    > "$work/ckpt.txt"
  inputs() { awk -v net="$1" '$0 == net " {" { inside = 1; next } inside && /sizes:/ { print $2; exit }' "$work/ckpt.txt"; }
  actor=$(inputs actor) critic=$(inputs critic)
  [ -n "$actor" ] && [ "$critic" = $((actor + 5)) ] || { echo "actor $actor inputs, critic $critic: expected actor + 5"; exit 1; }
  echo "distributed centralised critic: the critic takes $critic inputs, the actor $actor"
fi
# The agents' log-probabilities against the learner's (below 1e-3, into $gap), and the checkpoint
# holding SECTION: logprobs_match SECTION WHAT.
logprobs_match() {
  gap=$(sed -nE "s/.*log-probabilities and the learner's differ by at most ([-0-9.e+]+).*/\1/p" "$work/out.txt" "$work/run/"*.log | head -n 1)
  [ -n "$gap" ] || { echo "the trainer printed no log-probability gap"; exit 1; }
  awk -v g="$gap" 'BEGIN { exit !(g < 1e-3) }' || { echo "the agents' and the learner's log-probabilities differ by $gap"; exit 1; }
  protoc --decode=mapless.checkpoint.Checkpoint -I"$src/idl" "$src/idl/mapless_checkpoint.proto" < "$work/run/robot0.ckpt" \
    > "$work/ckpt.txt"
  grep -q "^$1 {" "$work/ckpt.txt" || { echo "the checkpoint has no $2"; exit 1; }
}
if [ "${3:-}" = recurrent ] || [ "${3:-}" = late ]; then
  logprobs_match actor_core "recurrent core"
  echo "distributed recurrent training: both robots' returns rose; the learner replays the agents' sequences to $gap"
fi
if [ "${3:-}" = points ]; then
  logprobs_match actor_points "point encoder"
  echo "distributed point-encoder training: both robots' returns rose; the agents' log-probabilities are the learner's to $gap"
fi
if [ "${3:-}" = late ]; then
  dropped=0
  for r in 0 1; do
    d=$(agent_count "$work/run/agent$r.log" "transitions dropped")
    [ -n "$d" ] || { echo "agent $r reports no dropped transitions"; exit 1; }
    dropped=$((dropped + d))
  done
  [ "$dropped" -gt 0 ] || { echo "no transition was dropped with a deadline of 1 ms: the late moves were not exercised"; exit 1; }
  echo "late moves: the agents dropped $dropped transitions the simulator did not apply; the replay still matches to $gap"
fi
lagged() {  # the decisions agent R took with the weights before its round's, as its log says
  agent_count "$work/run/agent$1.log" "decisions with the previous weights"
}
if [ "${3:-}" = lag ]; then
  for r in 0 1; do
    n=$(lagged "$r")
    [ -n "$n" ] && [ "$n" -gt 0 ] || { echo "agent $r never acted while the trainer updated ($n)"; exit 1; }
  done
  grep -q "differ by at most" "$work/out.txt" "$work/run/trainer.log" && { echo "a log-probability gap reported with policy lag"; exit 1; }
  echo "distributed training with policy lag: both robots' returns rose; agent 0 took $(lagged 0) decisions while the trainer updated"
else
  for r in 0 1; do
    [ "$(lagged "$r")" = 0 ] || { echo "agent $r acted with old weights without policy lag ($(lagged "$r"))"; exit 1; }
  done
fi
echo "distributed shared training: both robots' returns rose; one checkpoint runs a team of three"
