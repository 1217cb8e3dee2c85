#!/usr/bin/env bash
# --help on every command and subcommand: exits 0, prints on stdout what the command does and its
# options (with their defaults where they have one); a usage error exits 2 and names the program.
# usage: help_test.sh BIN
set -uo pipefail
bin="$1"
src="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
fail=0
check() {  # check "PROGRAM WORDS" EXPECTED...
  local cmd="$1"
  shift
  local out rc
  out="$($bin/$cmd --help 2>/dev/null)"
  rc=$?
  if [ $rc -ne 0 ]; then echo "FAIL: $cmd --help exited $rc"; fail=1; return; fi
  for e in "$@"; do
    if ! grep -qF -- "$e" <<<"$out"; then echo "FAIL: $cmd --help does not show '$e'"; fail=1; fi
  done
  echo "ok: $cmd --help"
}
check "mapless" train eval launch bench export-policy render optimum random-walk
check "mapless train" --config --steps --out --seed --init
check "mapless train-openings" --config --out --steps "2000000" --envs --threads --cell-reward --metre-cost --temperature-m --decision-steps --team-cells
check "mapless eval" --config --episodes "50" --baseline --greedy --policy --json --map --mcap --openings-policy
check "mapless random-walk" --config --episodes
check "mapless launch" --config --episodes "10" --train --envs --profile --policy --view --mcap --tick-ms --observers
check "mapless bench dds" --config --agents "1,2,4,8" --ticks "3000" --profiles --json
check "mapless bench targets" --core --dds
check "mapless bench" dds targets
check "mapless export-policy" --in --out
check "mapless render" --config --record --png --cell-px "16"
check "mapless optimum" --config --map
check "mapless-sim" --config --envs --episodes --deadline-ms "2000" --records --domain --profile "udp_loopback" --observers --tick-ms
check "mapless-agent" --config --robot-id --policy --greedy --train --exchange-timeout-ms --ros2 --namespace --cmd-vel --steps
check "mapless-trainer" --config --envs --steps --out --resume
check "mapless-view" --config --port "8765" --bind "127.0.0.1" --mcap --env --max-rate --client-queue --no-server --keep-going
# Usage errors: exit 2, the program and the option named, on stderr.
usage_error() {  # usage_error EXPECTED PROGRAM ARGS...
  local expected="$1"
  shift
  local err rc
  err="$("$bin/$1" "${@:2}" 2>&1 >/dev/null)"
  rc=$?
  if [ $rc -ne 2 ] || ! grep -qF -- "$expected" <<<"$err"; then
    echo "FAIL: '$*' exited $rc with: $err (expected exit 2 and '$expected')"
    fail=1
  else
    echo "ok: '$*' -> $(head -1 <<<"$err")"
  fi
}
usage_error "mapless eval: --episodes: '0': expected an integer in [1, 1000000]" mapless eval --config x --episodes 0
usage_error "mapless train: --config is required" mapless train
usage_error "mapless: unknown command 'nope'" mapless nope
usage_error "mapless-sim: --envs: '0': expected an integer in [1, 1024]" mapless-sim --config x --envs 0
usage_error "mapless-agent: --robot-id is required" mapless-agent --config x
usage_error "mapless-trainer: The following argument was not expected: stray" mapless-trainer --config x stray
usage_error "mapless-view: --port: '70000': expected an integer in [0, 65535]" mapless-view --config x --port 70000
usage_error "mapless launch: --policy: 'zero=a': expected ROBOT=CHECKPOINT" mapless launch --config x --policy zero=a
MAPLESS_DOMAIN=abc usage_error "MAPLESS_DOMAIN=abc: expected a DDS domain id in [0, 232]" mapless launch --config x
MAPLESS_DOMAIN=233 usage_error "MAPLESS_DOMAIN=233: expected a DDS domain id in [0, 232]" mapless bench dds --config x
MAPLESS_DOMAIN=232 usage_error "go past the last domain, 232: set MAPLESS_DOMAIN lower" mapless bench dds --config "$src/tests/data/eight_robots.pbtxt" --agents 1,2
usage_error "mapless bench: the benchmark to run is missing or unknown" mapless bench nope
if [ $fail -ne 0 ]; then exit 1; fi
echo "help: every command and subcommand lists its options"
