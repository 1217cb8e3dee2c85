#!/usr/bin/env bash
# Runs the README's and the manual's runnable command blocks as written, on short settings: every
# fenced sh block that follows a line "<!-- runnable -->" in README.md, CONTRIBUTING.md and
# docs/*.md, one command a line, in a scratch folder that sees the source tree and the build (so
# that what they write, runs/ and the like, stays there). Short settings: --steps, --episodes and
# --ticks are lowered to at most 4096, 2 and 300; nothing else is changed.
# usage: docs_commands_test.sh SRC BUILD WORK
set -uo pipefail
src="$1" build="$2" work="$3"
rm -rf "$work" && mkdir -p "$work"
for d in deploy simulator tests docs idl; do ln -s "$src/$d" "$work/$d"; done
ln -s "$build" "$work/build"
export MAPLESS_BIN_DIR="$build/bin"
# The commands' `mapless launch` and `bench dds` runs take their DDS domains from here instead of
# from their process ids, which could draw a domain that a DDS test running beside this one uses.
export MAPLESS_DOMAIN=210

shorten() {
  sed -E -e 's/--steps ([0-9]+)/--steps \1@steps/; s/--episodes ([0-9]+)/--episodes \1@episodes/; s/--ticks ([0-9]+)/--ticks \1@ticks/' <<<"$1" |
    awk '{
      while (match($0, /[0-9]+@(steps|episodes|ticks)/)) {
        v = substr($0, RSTART, RLENGTH); n = v; sub(/@.*/, "", n); kind = v; sub(/.*@/, "", kind)
        cap = kind == "steps" ? 4096 : kind == "episodes" ? 2 : 300
        if (n + 0 > cap) n = cap
        $0 = substr($0, 1, RSTART - 1) n substr($0, RSTART + RLENGTH)
      }
      print
    }'
}

blocks=0 commands=0 failed=0
for page in "$src/README.md" "$src/CONTRIBUTING.md" "$src"/docs/*.md; do
  rel="${page#"$src"/}"
  state=0 n=0
  while IFS= read -r line || [ -n "$line" ]; do
    n=$((n + 1))
    case $state in
      0) [ "$line" = "<!-- runnable -->" ] && state=1 ;;
      1) if [ "$line" = '```sh' ]; then state=2; blocks=$((blocks + 1)); else
           echo "FAIL: $rel:$n: a runnable marker must be followed by a \`\`\`sh block"; failed=1; state=0; fi ;;
      2) if [ "$line" = '```' ]; then state=0; continue; fi
         cmd="${line%%  #*}"
         [[ "$cmd" =~ ^[[:space:]]*(#|$) ]] && continue
         cmd="$(shorten "$cmd")"
         commands=$((commands + 1))
         log="$work/command_$commands.log"
         t0=$SECONDS
         if (cd "$work" && timeout 300 bash -c "$cmd") > "$log" 2>&1; then
           echo "ok ($((SECONDS - t0)) s): $rel:$n: $cmd"
         else
           echo "FAIL: $rel:$n: $cmd (exit $?); its output:"; tail -20 "$log"; failed=1
         fi ;;
    esac
  done < "$page"
  [ $state = 2 ] && { echo "FAIL: $rel: a runnable block is not closed"; failed=1; }
done
# Every relative link of these pages names a file that exists.
for page in "$src/README.md" "$src/CONTRIBUTING.md" "$src"/docs/*.md; do
  while IFS= read -r target; do
    file="${target%%#*}"
    [ -z "$file" ] && continue
    [ -e "$(dirname "$page")/$file" ] || { echo "FAIL: ${page#"$src"/} links to $target, which does not exist"; failed=1; }
  done < <(grep -oE '\]\([^)# ]+(#[^)]*)?\)' "$page" | sed -E 's/^\]\((.*)\)$/\1/' | grep -vE '^(https?|mailto):')
done
[ $blocks -gt 0 ] || { echo "FAIL: no runnable block found"; exit 1; }
[ $failed = 0 ] || exit 1
echo "docs: $commands commands of $blocks runnable blocks ran as written"
