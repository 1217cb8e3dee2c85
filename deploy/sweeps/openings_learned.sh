#!/usr/bin/env bash
# The map-free explorer's learned choice of opening (`mapless train-openings`) beside the hand rule
# it starts from and the frontier explorer, on the same starts and budgets (3,000 steps and 200 m a
# robot, the experiment openings_learned.pbtxt): the validation families, where it is chosen, then
# the test maps for the record; then the memory's targets beside what the same run measured, each
# met or by how much missed (judged on the learned choice, the shipped map-free explorer).
# Writes docs/results/openings_learned.md and memory_targets.md, and the sections of the README and
# docs/experiments.md between the openings_learned and memory-targets markers.
# Usage: deploy/sweeps/openings_learned.sh [EPISODES [POLICY]]   (default 50 episodes a row; POLICY
# default deploy/policies/openings/choice.pbtxt, as `mapless train-openings` wrote it)
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/../common.sh"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
sweep_begin openings_learned 50 "${1:-}"
policy="${2:-$MAPLESS_ROOT/deploy/policies/openings/choice.pbtxt}"
sweep_experiment "$X/openings_learned.pbtxt" > "$work/x.pbtxt"
row() {  # row LABEL MAP ROBOTS [KEY]: the hand rule, the learned choice and frontier on the same starts
  local label="$1" map="$2" n="$3" key="${4:-}"
  echo "  $label, $n robot(s)" >&2
  "$M" eval --config "$work/x.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --baseline frontier --json "$work/f.json" > /dev/null
  "$M" eval --config "$work/x.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --baseline openings --json "$work/h.json" > /dev/null
  "$M" eval --config "$work/x.pbtxt" --map "$map" --robots "$n" --episodes "$episodes" --baseline openings --greedy \
    --openings-policy "$policy" --json "$work/l.json" > /dev/null
  echo "| $label | $n | openings, hand rule | $(sweep_eval_stats "$work/h.json") | $(sweep_ratio "$(sweep_path_of "$work/h.json")" "$(sweep_path_of "$work/f.json")") |"
  echo "| $label | $n | openings, learned choice (greedy) | $(sweep_eval_stats "$work/l.json") | $(sweep_ratio "$(sweep_path_of "$work/l.json")" "$(sweep_path_of "$work/f.json")") |"
  echo "| $label | $n | frontier (Yamauchi) | $(sweep_eval_stats "$work/f.json") | 1.00 |"
  if [ -n "$key" ]; then  # kept for the targets table
    for m in f h l; do cp "$work/$m.json" "$work/${key}_$m.json"; done
  fi
}
{
  echo "Measured by \`deploy/sweeps/openings_learned.sh $episodes\` ($episodes episodes per row, seed 1) on $(sweep_machine),"
  echo "with the policy \`${policy#"$MAPLESS_ROOT"/}\` ($(sed -n 's/^env_steps: //p' "$policy") team steps of training)."
  echo "Budgets: 3,000 steps and 200 m per robot. Path ratio: the method's path per robot over frontier's on the same starts."
  echo
  echo "| family | robots | method | success | path per robot (m) | exploration rate | walls | robots hit | path ratio |"
  echo "|---|---|---|---|---|---|---|---|---|"
  sweep_validation_rows row
  echo
  echo "**The test maps**, for the record (chosen on nothing here; the same budgets):"
  echo
  echo "| map | robots | method | success | path per robot (m) | exploration rate | walls | robots hit | path ratio |"
  echo "|---|---|---|---|---|---|---|---|---|"
  sweep_test_rows row
} > "$out.tmp"

# The memory's targets beside what this run measured: met (by the learned choice) or by how much
# missed, with the hand rule and frontier on the same starts.
targets="$MAPLESS_ROOT/docs/results/memory_targets.md"
# jq: a number to 2 decimals ("1.00", "12.20").
f2='def f2: (. * 100 | round) as $x | "\($x / 100 | floor).\($x % 100 | tostring | if length < 2 then "0" + . else . end)";'
stat() {  # stat KEY METHOD: "success, path m (ratio x)" of that row
  jq -rn --slurpfile m "$work/$1_$2.json" --slurpfile f "$work/$1_f.json" "$f2"'
    "\($m[0].success_rate | f2), \($m[0].path_length_m.mean | f2) m" +
     (if $f[0].path_length_m.mean > 0 then " (\($m[0].path_length_m.mean / $f[0].path_length_m.mean | f2) x)" else "" end)'
}
explore() {  # explore LABEL KEY SUCCESS RATIO: success >= SUCCESS and path <= RATIO x frontier's
  local label="$1" key="$2" s="$3" ratio="$4" met
  met=$(jq -rn --slurpfile m "$work/${key}_l.json" --slurpfile f "$work/${key}_f.json" --argjson s "$s" --argjson r "$ratio" "$f2"'
    ($m[0].success_rate) as $ms | ($m[0].path_length_m.mean / $f[0].path_length_m.mean) as $q |
    [ (if $ms < $s - 1e-9 then "success \($s - $ms | f2) short" else empty end),
      (if $q > $r then "path \($q | f2) x frontier, not \($r)" else empty end) ] |
    if length == 0 then "yes" else "**no**: " + join("; ") end')
  echo "| $label | success >= $s, path <= $ratio x frontier | $(stat "$key" l) | $(stat "$key" h) | $(stat "$key" f | sed 's/ (1.00 x)//') | $met |"
}
collide() {  # collide LABEL KEY: at most 2 % of episodes end in a collision
  local label="$1" key="$2"
  jq -rn --slurpfile l "$work/${key}_l.json" --slurpfile h "$work/${key}_h.json" --slurpfile f "$work/${key}_f.json" --arg what "$label" '
    def pct(x): "\(x.collision_rate * 100 | round) %";
    "| \($what) | <= 2 % of episodes end in a collision | \(pct($l[0])) | \(pct($h[0])) | \(pct($f[0])) | " +
    (if $l[0].collision_rate <= 0.02 then "yes" else "**no**: \(($l[0].collision_rate - 0.02) * 100 | round) points over" end) + " |"'
}
{
  echo "Measured by \`deploy/sweeps/openings_learned.sh $episodes\` on $(sweep_machine): the memory's targets beside what"
  echo "the run measured ($episodes episodes a row, 3,000 steps and 200 m a robot, frontier on the same starts). Each cell:"
  echo "success, path per robot (its ratio to frontier's); met: by the learned choice (\`openings_learned.pbtxt\`)."
  echo
  echo "| setting | target | learned choice | hand rule | frontier (Yamauchi) | met |"
  echo "|---|---|---|---|---|---|"
  explore "dungeon/test (32 maps), 1 robot" dungeon1 0.97 1.2
  explore "test1, 1 robot" test1 0.97 1.2
  explore "test2, 1 robot" test2 0.97 1.2
  explore "held-out buildings of 100 x 60 to 120 x 80, 4 robots" large4 0.90 1.4
  explore "office 100 x 60, 4 robots" office4 0.95 1.5
  collide "reference, 8 robots" reference8
  collide "dungeon/test, 8 robots" dungeon8
  jq -rn --slurpfile l "$work/office4_l.json" --slurpfile f "$work/office4_f.json" '
    ($l[0].message_bytes_per_robot_per_tick) as $b |
    "| bytes a robot sends a tick: trajectory and memory (4 robots, office) | <= 2 KB (2,048 bytes) | \($b) | \($b) | a shared map, free | " +
    (if $b <= 2048 then "yes" else "**no**: \($b - 2048) bytes over" end) + " |"'
} > "$targets.tmp"
sweep_publish openings_learned "$out"
sweep_publish memory-targets "$targets"
