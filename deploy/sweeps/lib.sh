# Shared by deploy/sweeps/*.sh (sourced after deploy/common.sh): the machine line of a table, an
# experiment file with its paths made absolute, and writing a table into docs/results/ and into
# the pages (README, docs/) between its markers.

# The start of every sweep: installs what is missing, builds, and sets episodes (the first
# argument, else DEFAULT), M (the mapless tool), X (the experiment files), MAPS, out (its table
# docs/results/NAME.md) and work (a temporary folder removed on exit).
sweep_begin() {  # sweep_begin NAME DEFAULT_EPISODES [EPISODES]
  "$MAPLESS_ROOT/deploy/install-deps.sh" >/dev/null
  mapless_build >/dev/null
  episodes="${3:-$2}"
  M="$MAPLESS_BUILD/bin/mapless"
  X="$MAPLESS_ROOT/deploy/experiments"
  MAPS="$MAPLESS_ROOT/simulator/maps"
  out="$MAPLESS_ROOT/docs/results/$1.md"
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
  mkdir -p "$(dirname "$out")"
}

# "on N cores of "CPU", DATE" for a table's first lines.
sweep_machine() { echo "$(nproc) cores of \"$(lscpu | sed -n 's/^Model name: *//p' | head -1)\", $(date -u +%Y-%m-%d)"; }

# An experiment file of deploy/experiments/ with its map and policy paths absolute (so that it can
# be written elsewhere); map symmetries left out when the second argument is "plain".
sweep_experiment() {  # sweep_experiment FILE [plain]
  local drop='/^$^/d'
  [ "${2:-}" = plain ] && drop='/map_symmetry:/d'
  sed -e "s|\"\.\./\.\./|\"$MAPLESS_ROOT/|g" -e "s|\"\.\./policies|\"$MAPLESS_ROOT/deploy/policies|g" -e "$drop" "$1"
}

# Moves OUT.tmp to OUT and puts OUT between <!-- NAME:begin --> and <!-- NAME:end --> in every
# page that has those markers (the README and the manual in docs/).
sweep_publish() {  # sweep_publish NAME OUT
  local name="$1" out="$2" page found=0
  mv "$out.tmp" "$out"
  for page in "$MAPLESS_ROOT/README.md" "$MAPLESS_ROOT"/docs/*.md; do
    grep -qxF "<!-- $name:begin -->" "$page" || continue
    found=1
    awk -v file="$out" -v b="<!-- $name:begin -->" -v e="<!-- $name:end -->" '
      $0 == b { print; while ((getline line < file) > 0) print line; close(file); skip = 1; next }
      $0 == e { skip = 0 }
      !skip { print }
    ' "$page" > "$page.tmp"
    mv "$page.tmp" "$page"
    echo "wrote $out into ${page#"$MAPLESS_ROOT"/}'s $name section" >&2
  done
  [ $found = 1 ] || { echo "sweep_publish: no page has the markers <!-- $name:begin -->" >&2; return 1; }
}

# The experiment FILE (paths made absolute) with the |-separated lines EXTRA added, at its
# indentation, after its line KEY (leading spaces aside), or in its place when KEY is ~LINE: an
# arm of an ablation.
sweep_add_lines() {  # sweep_add_lines FILE KEY EXTRA   (KEY ~LINE: EXTRA replaces LINE)
  sweep_experiment "$1" | awk -v key="$2" -v extra="$3" '
    BEGIN { replace = substr(key, 1, 1) == "~"; if (replace) key = substr(key, 2) }
    { line = $0; ind = $0; sub(/^ +/, "", line); sub(/[^ ].*$/, "", ind); if (!(replace && line == key)) print }
    line == key { n = split(extra, add, "|"); for (i = 1; i <= n; i++) if (add[i] != "") print ind add[i] }'
}

# An ablation's arm NAME|KEY|EXTRA of the experiment BASE (sweep_add_lines KEY EXTRA) written to
# OUT; sets name, key, extra, and change: the added lines as an ablation's table shows them.
sweep_arm() {  # sweep_arm BASE ARM OUT
  name="${2%%|*}"
  local rest="${2#*|}"
  key="${rest%%|*}" extra="${rest#*|}"
  change="-"
  [ -z "$extra" ] || change="\`${extra//|/\`, \`}\`"
  sweep_add_lines "$1" "$key" "$extra" > "$3"
}

# "success | path mean ± std | rate | walls | robots" of one `mapless eval --json` summary: the
# columns of an ablation's table.
sweep_eval_stats() {  # sweep_eval_stats JSON
  jq -r '"\(.success_rate * 1000 | round / 1000) | \(.path_length_m.mean * 100 | round / 100) ± \(.path_length_m.std * 100 | round / 100) | \(.exploration_rate.mean * 1000 | round / 1000) | \(.wall_collision_rate * 100 | round)% | \(.robot_collision_rate * 100 | round)%"' "$1"
}

# Calls ROW LABEL MAP ROBOTS for each of the five validation rows of the map-free tables: the
# validation family (40 x 30 to 120 x 80) with 4 robots and with 1, the small buildings with 1 and
# with 4, and the large ones (100 x 60 to 120 x 80) with 4.
sweep_validation_rows() {  # sweep_validation_rows ROW
  local g="$MAPLESS_ROOT/simulator/maps/generated" spec label map n
  for spec in "validation (20 buildings, 40 x 30 to 120 x 80)|$g/validation|4" "validation|$g/validation|1" \
              "validation_small (100 buildings, 36 x 24 to 48 x 30)|$g/validation_small|1" "validation_small|$g/validation_small|4" \
              "validation_large (40 buildings, 100 x 60 to 120 x 80)|$g/validation_large|4"; do
    IFS='|' read -r label map n <<< "$spec"
    "$1" "$label" "$map" "$n"
  done
}

# Calls ROW LABEL MAP ROBOTS KEY for each test map of the map-free tables, KEY naming the row for
# the memory's targets table: dungeon/test, test1 and test2 alone, the office and the held-out
# large buildings with 4 robots, the reference map and dungeon/test with 8.
sweep_test_rows() {  # sweep_test_rows ROW
  local m="$MAPLESS_ROOT/simulator/maps" spec label map n key
  for spec in "dungeon/test (32 maps)|$m/dungeon/test|1|dungeon1" "test1|$m/seed/test1.txt|1|test1" \
              "test2|$m/seed/test2.txt|1|test2" "office 100 x 60|$m/large/office_100x60.txt|4|office4" \
              "held-out buildings, large (20)|$m/generated/test/large|4|large4" "reference|$m/seed/reference.txt|8|reference8" \
              "dungeon/test (32 maps)|$m/dungeon/test|8|dungeon8"; do
    IFS='|' read -r label map n key <<< "$spec"
    "$1" "$label" "$map" "$n" "$key"
  done
}

# The mean path per robot (m) of one `mapless eval --json` summary.
sweep_path_of() { jq -r '.path_length_m.mean' "$1"; }

# A over B to 2 decimals ("-" when B is not positive): a path ratio.
sweep_ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else print "-" }'; }

# An experiment (on stdin) whose episodes of 3,000 steps get STEPS steps and a path budget of
# PATH_M metres per robot: the budgets of the general explorer's tables.
sweep_budget() {  # sweep_budget STEPS PATH_M < FILE
  sed -e "s|max_episode_steps: 3000|max_episode_steps: $1\n  max_path_m: $2|"
}

# The general experiment as the ablations fine-tune it: from the network shipped before 2026-12-22
# (general_64.pbtxt, which they were measured against), with a 200 m path
# budget per robot (the validation family's buildings are up to 120 x 80), no policy to write over.
sweep_general_finetune() {
  sweep_experiment "$X/general_64.pbtxt" | sweep_budget 3000 200 | sed \
    -e "s|^\( *\)init: .*|\1init: \"$MAPLESS_ROOT/deploy/policies/general_64/robot0.ckpt\"|" -e '/^ *policy:/d'
}
