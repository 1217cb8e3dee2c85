#!/usr/bin/env bash
# Every arm of the fine-tuning ablations (deploy/sweeps/observation.sh, reward_shaping.sh) makes a
# valid experiment that differs from the base as the arm says: its added lines are in, a replaced
# line is gone, and mapless loads it and runs an episode. An arm with a typo would otherwise only
# fail hours into a sweep.
# usage: sweep_arms_test.sh ROOT BIN WORK
set -euo pipefail
root="$1" bin="$2" work="$3"
rm -rf "$work"
mkdir -p "$work"
source "$root/deploy/common.sh"
source "$root/deploy/sweeps/lib.sh"
X="$root/deploy/experiments"
sweep_general_finetune > "$work/base.pbtxt"
arms=0
for script in observation reward_shaping; do
  # The quoted name|key|extra strings of the script's `for arm in ...; do` list.
  mapfile -t list < <(awk '/for arm in/ { on = 1 } on { print } on && /; do/ { exit }' "$root/deploy/sweeps/$script.sh" |
    grep -o '"[^"]*|[^"]*|[^"]*"' | tr -d '"')
  [ "${#list[@]}" -gt 0 ] || { echo "FAIL: no arms found in $script.sh"; exit 1; }
  for arm in "${list[@]}"; do
    f="$work/arm.pbtxt"
    sweep_arm "$work/base.pbtxt" "$arm" "$f"  # as the sweeps make it: sets name, key, extra
    if [ "${key:0:1}" = "~" ]; then
      line="${key:1}"
      [ "$(grep -cxF -- "$line" <(sed 's/^ *//' "$f"))" = 0 ] || { echo "FAIL: $script, $name: '$line' still there"; exit 1; }
    else
      grep -qxF -- "$key" <(sed 's/^ *//' "$f") || { echo "FAIL: $script, $name: '$key' not in the base"; exit 1; }
    fi
    IFS='|' read -ra added <<< "$extra"
    for a in "${added[@]}"; do
      [ -z "$a" ] || grep -qxF -- "$a" <(sed 's/^ *//' "$f") || { echo "FAIL: $script, $name: '$a' not added"; exit 1; }
    done
    want=$(( $(wc -l < "$work/base.pbtxt") + $(grep -c . <<< "${extra//|/$'\n'}" || true) - $([ "${key:0:1}" = "~" ] && echo 1 || echo 0) ))
    [ "$(wc -l < "$f")" = "$want" ] || { echo "FAIL: $script, $name: $(wc -l < "$f") lines, expected $want"; exit 1; }
    if ! "$bin/mapless" eval --config "$f" --map "$root/simulator/maps/seed/reference.txt" --robots 1 --episodes 1 \
      --baseline random > "$work/eval.log" 2>&1; then
      echo "FAIL: $script, $name: mapless refused the arm's experiment:"
      cat "$work/eval.log"
      exit 1
    fi
    echo "ok: $script, $name"
    arms=$((arms + 1))
  done
done
echo "sweep arms: $arms arms of 2 ablations make valid experiments"
