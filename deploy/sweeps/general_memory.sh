#!/usr/bin/env bash
# The general network reading the memory of what was seen: the shipped general network fine-tuned
# for 3 M env steps with the memory's 16 nearest openings and 16 nearest viewpoints in its state
# (deploy/experiments/general_memory.pbtxt), against the same fine-tuning without the memory (the
# same file less its seen block) and the shipped network itself, on the validation families, with
# the general tables' budgets (3,000 steps and 200 m a robot) and frontier on the same starts.
# Writes docs/results/general_memory.md and the section of docs/experiments.md between the
# general_memory markers. Trains twice (about 15 min on 2 cores), then evaluates.
# Usage: deploy/sweeps/general_memory.sh [EPISODES]   (default 50 episodes a row)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin general_memory 50 "${1:-}"
sweep_experiment "$X/general_memory.pbtxt" > "$work/memory.pbtxt"
# The control: the same fine-tuning with no memory.
awk '/^  seen \{/ { skip = 1; next } skip && /^  \}/ { skip = 0; next } !skip' "$work/memory.pbtxt" > "$work/plain.pbtxt"
grep -q "state_openings" "$work/plain.pbtxt" && { echo "the control still has a memory" >&2; exit 1; }
for arm in memory plain; do
  echo "  training: $arm" >&2
  "$M" train --config "$work/$arm.pbtxt" --out "$work/$arm" --json "$work/$arm-train.json" > "$work/$arm-train.log"
done
sweep_budget 3000 200 < "$work/memory.pbtxt" > "$work/memory-eval.pbtxt"
sweep_budget 3000 200 < "$work/plain.pbtxt" > "$work/plain-eval.pbtxt"
trained() {  # trained ARM: "N M env steps in T min (S k env-steps/s)"
  jq -r '"\(.env_steps / 1e6 * 100 | round / 100) M env steps in \(.wall_s / 60 * 10 | round / 10) min, \(.load_s | round) s loading (\(.env_steps_per_s / 1000 * 10 | round / 10) k env-steps/s)"' "$work/$1-train.json"
}
row() {  # row LABEL MAP ROBOTS
  local label="$1" map="$2" n="$3"
  echo "  $label, $n robot(s)" >&2
  "$M" eval --config "$work/plain-eval.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --baseline frontier --json "$work/f.json" > /dev/null
  "$M" eval --config "$work/plain-eval.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --greedy \
    --policy "0=$MAPLESS_ROOT/deploy/policies/general/robot0.ckpt" --json "$work/s.json" > /dev/null
  "$M" eval --config "$work/plain-eval.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --greedy \
    --policy "0=$work/plain/robot0.ckpt" --json "$work/p.json" > /dev/null
  "$M" eval --config "$work/memory-eval.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --greedy \
    --policy "0=$work/memory/robot0.ckpt" --json "$work/m.json" > /dev/null
  local f
  f="$(sweep_path_of "$work/f.json")"
  echo "| $label | $n | general network, shipped | $(sweep_eval_stats "$work/s.json") | $(sweep_ratio "$(sweep_path_of "$work/s.json")" "$f") |"
  echo "| $label | $n | fine-tuned 3 M steps, no memory | $(sweep_eval_stats "$work/p.json") | $(sweep_ratio "$(sweep_path_of "$work/p.json")" "$f") |"
  echo "| $label | $n | fine-tuned 3 M steps, reading the memory | $(sweep_eval_stats "$work/m.json") | $(sweep_ratio "$(sweep_path_of "$work/m.json")" "$f") |"
  echo "| $label | $n | frontier (Yamauchi) | $(sweep_eval_stats "$work/f.json") | 1.00 |"
}
{
  echo "Measured by \`deploy/sweeps/general_memory.sh $episodes\` ($episodes episodes per row, greedy, seed 1) on $(sweep_machine)."
  echo "Fine-tuning from \`deploy/policies/general/robot0.ckpt\`: reading the memory, $(trained memory); without, $(trained plain)."
  echo "Budgets: 3,000 steps and 200 m per robot. Path ratio: the method's path per robot over frontier's on the same starts."
  echo
  echo "| family | robots | method | success | path per robot (m) | exploration rate | walls | robots hit | path ratio |"
  echo "|---|---|---|---|---|---|---|---|---|"
  sweep_validation_rows row
} > "$out.tmp"
sweep_publish general_memory "$out"
