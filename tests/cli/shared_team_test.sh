#!/usr/bin/env bash
# One network for any team size: `mapless train` with team.share_policy writes one checkpoint that
# `mapless eval --robots N` runs for teams of 1, 2 and 4 on a generated building (named, not a
# file), whose record renders; --robots with an experiment of one network per robot is refused by
# name, and baselines take it with any experiment.
# usage: shared_team_test.sh BIN_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
bin="$1" src="$2" work="$3"
rm -rf "$work" && mkdir -p "$work"
cat > "$work/shared.pbtxt" <<CFG
name: "shared"
map: "generated:rooms_40x30_3"
world { num_robots: 2 max_episode_steps: 300 }
exploration { trajectory_points: 20 mask_collision_moves: true }
team { share_policy: true }
robot { policy: "run/robot0.ckpt" }
ppo { rollout_steps: 64 }
train { total_steps: 20000 }
CFG
"$bin/mapless" train --config "$work/shared.pbtxt" --out "$work/run" > "$work/train.txt" 2>&1
ls "$work/run" > "$work/run.txt"
if [ "$(grep -c '\.ckpt$' "$work/run.txt")" != 1 ] || ! grep -q '^robot0\.ckpt$' "$work/run.txt"; then
  echo "expected one checkpoint, robot0.ckpt, got:"; cat "$work/run.txt"; exit 1
fi
for n in 1 2 4; do
  "$bin/mapless" eval --config "$work/shared.pbtxt" --robots "$n" --episodes 3 --greedy --records "$work/rec$n" \
    > "$work/eval$n.txt"
  grep -q "^shared: $n robot(s), 3 episodes" "$work/eval$n.txt" || { echo "--robots $n:"; cat "$work/eval$n.txt"; exit 1; }
  grep -q 'map: "generated:rooms_40x30_3"' "$work/rec$n/episode_0.pbtxt" || { echo "record of --robots $n names no generated map"; exit 1; }
done
"$bin/mapless" render --config "$work/shared.pbtxt" --record "$work/rec4/episode_0.pbtxt" --png "$work/four.png" > /dev/null
[ -s "$work/four.png" ] || { echo "render of a generated building's record wrote nothing"; exit 1; }
if "$bin/mapless" eval --config "$src/deploy/experiments/reference_2robots_both.pbtxt" --robots 4 --episodes 1 \
  > "$work/refused.txt" 2>&1; then
  echo "--robots with one network per robot was not refused"; exit 1
fi
grep -q "share_policy" "$work/refused.txt" || { cat "$work/refused.txt"; exit 1; }
"$bin/mapless" eval --config "$src/deploy/experiments/reference_2robots_both.pbtxt" --robots 4 --episodes 2 \
  --baseline frontier > "$work/frontier.txt"
grep -q "4 robot(s), 2 episodes, frontier baseline" "$work/frontier.txt" || { cat "$work/frontier.txt"; exit 1; }
echo "shared team: one checkpoint ran teams of 1, 2 and 4 on a generated building"
