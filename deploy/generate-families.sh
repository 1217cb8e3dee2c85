#!/usr/bin/env bash
# Writes the generated building families under simulator/maps/generated/ (or OUT_DIR): held-out test
# buildings, whose seeds no training experiment uses, and a validation family to choose designs and
# hyperparameters on. Each building is `mapless generate-maps --kind K --size WxH --seed S`, so
# any one can be rebuilt alone, and an experiment can name it "generated:K_WxH_S".
#   test/large:      20 buildings of 100 x 60 to 120 x 80 cells, seeds 100000-100019
#   test/small:      20 buildings of 40 x 30 to 80 x 50 cells, seeds 100100-100119
#   validation:      20 buildings of 40 x 30 to 120 x 80 cells, seeds 200000-200019
#   validation_wide: 100 buildings of the same sizes, seeds 200100-200199: a second validation
#                    family, five times as wide, for telling apart designs whose gap on 20
#                    buildings is within their noise
#   validation_small: 100 buildings of 36 x 24 to 48 x 30 cells, seeds 200300-200399: the size of
#                    dungeon/test, test1 and test2, for choosing on one robot in a small map
#   validation_large: 40 buildings of 100 x 60 to 120 x 80 cells (test/large's sizes), seeds
#                    200400-200439, for choosing on a team in a large building
# Training families (deploy/experiments/general.pbtxt) take seeds below 100000.
# usage: deploy/generate-families.sh [OUT_DIR]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
out="${1:-$MAPLESS_ROOT/simulator/maps/generated}"
[ -x "$MAPLESS_BUILD/bin/mapless" ] || mapless_build >/dev/null
kinds=(rooms corridors hall)
# family DIR FIRST_SEED COUNT SIZE...: building i has seed FIRST_SEED + i, kind i mod 3, size i mod
# #sizes.
family() {
  local dir="$1" first="$2" count="$3"
  shift 3
  local sizes=("$@")
  rm -rf "${out:?}/$dir"
  mkdir -p "$out/$dir"
  for i in $(seq 0 $((count - 1))); do
    "$MAPLESS_BUILD/bin/mapless" generate-maps --kind "${kinds[i % 3]}" --size "${sizes[i % ${#sizes[@]}]}" \
      --seed $((first + i)) --out "$out/$dir" > /dev/null
  done
}
family test/large 100000 20 100x60 110x70 120x80 104x64 116x76
family test/small 100100 20 40x30 60x40 80x50 50x36 70x44
family validation 200000 20 40x30 60x40 80x50 100x60 120x80
family validation_wide 200100 100 40x30 60x40 80x50 100x60 120x80
family validation_small 200300 100 40x25 40x30 36x24 44x28 48x30
family validation_large 200400 40 100x60 110x70 120x80 104x64 116x76
echo "wrote $(find "$out" -name '*.txt' | wc -l) buildings under $out"
