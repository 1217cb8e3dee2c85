#!/usr/bin/env bash
# Plots (PNG, gnuplot) of the measured tables and of a training run, into docs/results/:
#   loss.png      exploration rate and path per robot against message loss (deploy/sweeps/loss.sh)
#   dropout.png   the same for policies trained with and without message dropout (deploy/sweeps/dropout.sh)
#   robots.png    path per robot and exploration rate against team size (deploy/sweeps/robots.sh)
#   noise.png     path per robot against range noise, beam dropout and pose drift (deploy/sweeps/noise.sh)
#   strategies.png  four robots' exploration rate and path against message loss, per strategy
#                 (deploy/sweeps/strategies.sh)
#   training.png  exploration rate, return, path length and entropy of a training run's CSV files
#                 (default deploy/policies/reference_masked, written by `mapless train --out`)
# Every point comes from those files; nothing is typed here. Usage: deploy/plots.sh [TRAINING_DIR]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
command -v gnuplot > /dev/null || "$MAPLESS_ROOT/deploy/install-deps.sh"
R="$MAPLESS_ROOT/docs/results"
train_dir="${1:-$MAPLESS_ROOT/deploy/policies/reference_masked}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cells() { awk -F'|' 'NF > 5 && $2 !~ /---/ && $2 !~ /^ *(robots|map) *$/ { for (i = 2; i < NF; i++) { gsub(/^ +| +$/, "", $i); printf "%s%s", $i, (i < NF - 1 ? "\t" : "\n") } }' "$1"; }
mean() { sed 's/ ±.*//'; }  # "0.935 ± 0.004" -> "0.935"
style='set terminal pngcairo noenhanced size 1200,450 font ",11"; set grid; set key outside right top; set datafile separator "\t"'

if [ -f "$R/loss.md" ]; then
  cells "$R/loss.md" | awk -F'\t' -v OFS='\t' '{
      p = $3; sub(/^Bernoulli /, "", p); sub(/ of datagrams$/, "", p)
      if (p ~ /Gilbert/) next
      print $1 "-" $2, p * 100, $5, $6 > ("'"$work"'/loss_" $1 "_" $2 ".tsv") }'
  # The module rows start at 0 % loss; the middleware rows share that point (no loss is no loss).
  for n in 2 4; do
    [ -f "$work/loss_${n}_middleware.tsv" ] || continue
    { grep -P "\t0\t" "$work/loss_${n}_module.tsv" || true; cat "$work/loss_${n}_middleware.tsv"; } > "$work/m.tsv" && mv "$work/m.tsv" "$work/loss_${n}_middleware.tsv"
  done
  gnuplot <<GP
$style
set output "$R/loss.png"
set multiplot layout 1,2 title "Lost trajectory messages, reference map, real processes over DDS (deploy/sweeps/loss.sh)"
set xlabel "messages lost (%)"; set ylabel "team exploration rate"; set yrange [0.85:0.96]
plot for [f in "2_module 2_middleware 4_module 4_middleware"] "$work/loss_".f.".tsv" using 2:3 with linespoints title f
set ylabel "path per robot (m)"; set yrange [0:*]
plot for [f in "2_module 2_middleware 4_module 4_middleware"] "$work/loss_".f.".tsv" using 2:4 with linespoints title f
unset multiplot
GP
  echo "plots: $R/loss.png" >&2
fi

if [ -f "$R/dropout.md" ]; then
  cells "$R/dropout.md" | awk -F'\t' -v OFS='\t' -v d="$work" '{
      f = ($1 ~ /with 50/) ? "dropout" : "plain"; r = $4; sub(/ .*/, "", r); p = $5; sub(/ .*/, "", p)
      print $2 * 100, r, p > (d "/dropout_" f ".tsv") }'
  gnuplot <<GP
$style
set output "$R/dropout.png"
set multiplot layout 1,2 title "Two robots under message loss, trained without and with 50 % message dropout (deploy/sweeps/dropout.sh)"
set xlabel "messages lost (%)"; set ylabel "team exploration rate"; set yrange [0.85:0.96]
plot "$work/dropout_plain.tsv" using 1:2 with linespoints lw 2 title "trained without dropout", \
     "$work/dropout_dropout.tsv" using 1:2 with linespoints lw 2 title "with dropout"
set ylabel "path per robot (m)"; set yrange [0:*]
plot "$work/dropout_plain.tsv" using 1:3 with linespoints lw 2 title "trained without dropout", \
     "$work/dropout_dropout.tsv" using 1:3 with linespoints lw 2 title "with dropout"
unset multiplot
GP
  echo "plots: $R/dropout.png" >&2
fi

if [ -f "$R/robots.md" ]; then
  cells "$R/robots.md" | awk -F'\t' -v OFS='\t' -v d="$work" '{
      m = $1; sub(/ .*/, "", m); sub(/\//, "_", m); meth = $3; sub(/[ ,(].*/, "", meth)
      r = $4; sub(/ .*/, "", r); p = $5; sub(/ .*/, "", p)
      print $2, r, p > (d "/robots_" m "_" meth ".tsv") }'
  gnuplot <<GP
$style
set output "$R/robots.png"
set multiplot layout 1,2 title "Team size (deploy/sweeps/robots.sh): mapless (solid) and frontier (dashed)"
set logscale x 2; set xrange [0.9:9]; set xtics (1, 2, 4, 8); set xlabel "robots"
set ylabel "path per robot (m)"; set logscale y
plot for [m in "reference dungeon_test office"] "$work/robots_".m."_mapless.tsv" using 1:3 with linespoints lw 2 title m." mapless", \
     for [m in "reference dungeon_test office"] "$work/robots_".m."_frontier.tsv" using 1:3 with linespoints dt 2 title m." frontier"
unset logscale y; set ylabel "team exploration rate"; set yrange [0:1]
plot for [m in "reference dungeon_test office"] "$work/robots_".m."_mapless.tsv" using 1:2 with linespoints lw 2 title m." mapless", \
     for [m in "reference dungeon_test office"] "$work/robots_".m."_frontier.tsv" using 1:2 with linespoints dt 2 title m." frontier"
unset multiplot
GP
  echo "plots: $R/robots.png" >&2
fi

if [ -f "$R/noise.md" ]; then
  cells "$R/noise.md" | awk -F'\t' -v OFS='\t' -v d="$work" '{
      kind = "none"; x = 0; u = $2
      if (u ~ /range noise/) { kind = "range"; x = u; sub(/range noise /, "", x); sub(/ m/, "", x) }
      if (u ~ /dropout/) { kind = "dropout"; x = u; sub(/beam dropout /, "", x); sub(/ %/, "", x); x = x / 100 }
      if (u ~ /drift/) { kind = "drift"; x = u; sub(/pose drift /, "", x); sub(/ m\/m/, "", x) }
      meth = $3; sub(/[ ,(].*/, "", meth); p = $5; sub(/ .*/, "", p)
      if (kind == "none") { print x, p > (d "/noise_range_" $1 "_" meth ".tsv"); print x, p > (d "/noise_dropout_" $1 "_" meth ".tsv"); print x, p > (d "/noise_drift_" $1 "_" meth ".tsv") }
      else print x, p > (d "/noise_" kind "_" $1 "_" meth ".tsv") }'
  gnuplot <<GP
set terminal pngcairo noenhanced size 1500,450 font ",11"; set grid; set key top left; set datafile separator "\t"
set output "$R/noise.png"
set multiplot layout 1,3 title "Sensor and pose uncertainty, reference map (deploy/sweeps/noise.sh): path per robot; mapless solid, frontier dashed"
set ylabel "path per robot (m)"; set yrange [0:65]
do for [k in "range dropout drift"] {
  set xlabel (k eq "range" ? "range noise std (m)" : k eq "dropout" ? "beams dropped (share)" : "pose drift after 1 m (m)")
  plot for [n in "1 2"] "$work/noise_".k."_".n."_mapless.tsv" using 1:2 with linespoints lw 2 title n." robot(s) mapless", \
       for [n in "1 2"] "$work/noise_".k."_".n."_frontier.tsv" using 1:2 with linespoints dt 2 title n." robot(s) frontier"
}
unset multiplot
GP
  echo "plots: $R/noise.png" >&2
fi

if [ -f "$R/strategies.md" ]; then
  # Rows with a Bernoulli loss ("25 %"), by map, team size and strategy: loss, rate, path.
  cells "$R/strategies.md" | awk -F'\t' -v OFS='\t' -v d="$work" '$3 ~ /^[0-9]+ %$/ {
      m = ($1 ~ /office/) ? "office" : ($1 ~ /dungeon/) ? "dungeon" : "large"; s = $4; gsub(/[^a-z]+/, "_", s)
      l = $3; sub(/ %/, "", l); print l, $5, $6 > (d "/strategies_" m "_" $2 "_" s ".tsv") }'
  plots=""
  for m in dungeon office large; do
    [ -f "$work/strategies_${m}_4_mapless_general.tsv" ] && plots="$plots $m"
  done
  if [ -n "$plots" ]; then
    strategies="'mapless_general frontier_one_shared_grid frontier_maps_sent frontier_nothing_shared openings_memory_sent'"
    gnuplot <<GP
set terminal pngcairo noenhanced size 1400,900 font ",11"; set grid; set key inside bottom left font ",9"; set datafile separator "\t"
set xtics 0,25,100; set xrange [0:90]
set output "$R/strategies.png"
set multiplot layout 2,$(echo $plots | wc -w) title "Four robots under message loss, strategy by strategy (deploy/sweeps/strategies.sh)"
set xlabel "messages lost (%)"
$(for m in $plots; do echo "set title '$m'; set ylabel 'team exploration rate'; set yrange [*:*]; plot for [s in $strategies] '$work/strategies_${m}_4_'.s.'.tsv' using 1:2 with linespoints lw 2 title s"; done)
$(for m in $plots; do echo "set title '$m'; set ylabel 'path per robot (m)'; set yrange [0:*]; plot for [s in $strategies] '$work/strategies_${m}_4_'.s.'.tsv' using 1:3 with linespoints lw 2 title s"; done)
unset multiplot
GP
    echo "plots: $R/strategies.png" >&2
  fi
fi

if [ -f "$train_dir/episodes.csv" ] && [ -f "$train_dir/updates.csv" ]; then
  # Means over blocks of 500 episodes (the CSV has one row per episode, tens of thousands of rows).
  awk -F, 'NR > 1 { s += $1; r += $3; ret += $6; p += $7; n++; if (n == 500) { print s / n, r / n, ret / n, p / n; s = r = ret = p = n = 0 } }' \
    "$train_dir/episodes.csv" > "$work/episodes.tsv"
  awk -F, 'NR > 1 && $3 == 0 { s += $2; h += $7; n++; if (n == 20) { print s / n, h / n; s = h = n = 0 } }' "$train_dir/updates.csv" > "$work/updates.tsv"
  gnuplot <<GP
set terminal pngcairo noenhanced size 1400,800 font ",11"; set grid; unset key
set output "$R/training.png"
set multiplot layout 2,2 title "Training of $(basename "$train_dir") (episodes.csv, updates.csv; means of 500 episodes and of 20 updates)"
set xlabel "env steps"; set format x "%.0s%c"
set ylabel "exploration rate"; plot "$work/episodes.tsv" using 1:2 with lines lw 2
set ylabel "return"; plot "$work/episodes.tsv" using 1:3 with lines lw 2
set ylabel "path length (m)"; plot "$work/episodes.tsv" using 1:4 with lines lw 2
set ylabel "policy entropy"; plot "$work/updates.tsv" using 1:2 with lines lw 2
unset multiplot
GP
  echo "plots: $R/training.png" >&2
fi
