# The start of every multi-process DDS test, sourced right after `set -euo pipefail` with the
# script's own arguments (BIN SRC):
#   source "$(dirname "${BASH_SOURCE[0]}")/lib.sh" "$@"
# Sets `bin` and `src`; `work`, a new folder, removed on exit unless KEEP is set; `domain`, the DDS
# domain: MAPLESS_TEST_DOMAIN, else `default_domain` if the script set one before sourcing, else one
# derived from the shell's pid; `pids`, the processes the script starts (`... & pids+=($!)`). On
# exit every one of them still running is sent SIGTERM, and SIGKILL 2 s later; a script with more
# to undo defines `on_exit` (run after that, before the work folder goes).
bin="$1"
src="$2"
work="$(mktemp -d)"
domain="${MAPLESS_TEST_DOMAIN:-${default_domain:-$((150 + $$ % 40))}}"
pids=()
cleanup() {
  local p alive=()
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null && alive+=("$p"); done
  for _ in $(seq 20); do
    local still=()
    for p in "${alive[@]}"; do kill -0 "$p" 2>/dev/null && still+=("$p"); done
    alive=("${still[@]}")
    [ ${#alive[@]} -eq 0 ] && break
    sleep 0.1
  done
  for p in "${alive[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  if declare -F on_exit >/dev/null; then on_exit || true; fi
  [ -n "${KEEP:-}" ] || rm -rf "$work"
}
trap cleanup EXIT

# Exits the test unless robot R's mean return rose by more than 0.5 from its first 50 episodes to
# its last 50, as `mapless launch --train` printed them into OUT.
return_rose() {  # return_rose OUT R
  local line first last
  line=$(grep "robot $2: mean return" "$1") || { echo "no return line for robot $2"; exit 1; }
  first=$(echo "$line" | sed -E 's/.*first 50 episodes (-?[0-9.]+).*/\1/')
  last=$(echo "$line" | sed -E 's/.*last 50 (-?[0-9.]+).*/\1/')
  awk -v f="$first" -v l="$last" 'BEGIN { exit !(l > f + 0.5) }' || { echo "robot $2: return did not rise ($first -> $last)"; exit 1; }
}

# With "lag" as the test's third argument: cfg becomes its experiment with train.policy_lag 1 (the
# agents act on while the trainer updates), written to $work/lag.pbtxt with its paths made absolute.
with_policy_lag_if_asked() {  # with_policy_lag_if_asked "${3:-}"
  [ "$1" = lag ] || return 0
  sed -e 's|^train {|train {\n  policy_lag: 1|' -e 's|"\.\./\.\./|"'"$src"'/|' "$cfg" > "$work/lag.pbtxt"
  grep -q "policy_lag: 1" "$work/lag.pbtxt" || { echo "no policy lag in the experiment"; exit 1; }
  cfg="$work/lag.pbtxt"
}

# The last count an agent's log LOG gives before WHAT in its summary line ("transitions dropped",
# "decisions with the previous weights"); empty when the log has none.
agent_count() {  # agent_count LOG WHAT
  sed -nE "s/.* ([0-9]+) $2.*/\1/p" "$1" | tail -n 1
}

# With "lag" (the test's third argument, as FIRST): exits the test unless every agent log LOG says
# it took decisions with the weights before its round's, which only policy lag allows.
acted_with_lag_if_asked() {  # acted_with_lag_if_asked "${3:-}" LOG...
  [ "$1" = lag ] || return 0
  shift
  local log n
  for log in "$@"; do
    n=$(agent_count "$log" "decisions with the previous weights")
    [ -n "$n" ] && [ "$n" -gt 0 ] || { echo "$(basename "$log"): no decision with the previous weights under policy lag ($n)"; exit 1; }
  done
}
