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
