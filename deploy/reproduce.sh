#!/usr/bin/env bash
# Runs the experiments and regenerates the measured tables (README, docs/) and the plots under
# docs/results/ (nothing in them is typed by hand):
#   results   the shipped policies and the baselines on every map (deploy/results.sh)
#   loss      lossy communication through the real processes (deploy/sweeps/loss.sh)
#   dropout   two robots trained with and without message dropout, under loss (deploy/sweeps/dropout.sh)
#   robots    teams of 1 to 8 robots on three kinds of map (deploy/sweeps/robots.sh)
#   noise     laser noise, beam dropout and pose drift (deploy/sweeps/noise.sh)
#   generalization  one-robot policies on maps seen and unseen (deploy/sweeps/generalization.sh)
#   general   the general explorer, teams of 1 to 8 on unseen maps and by building size (deploy/sweeps/general.sh)
#   shaping   reward shaping and a centralised critic, trained per arm (deploy/sweeps/reward_shaping.sh; about
#             40 min here, so only when named: not part of the default set)
#   observation  range sectors and a recurrent core for the general explorer, trained per arm
#             (deploy/sweeps/observation.sh; about an hour here, only when named)
#   pictures  episode pictures (deploy/pictures.sh)
#   plots     the PNGs (deploy/plots.sh)
# Usage: deploy/reproduce.sh [--quick] [EXPERIMENT...]   (default: all; --quick: few episodes,
# for a look in about a minute; its figures are noisier than the published ones).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
quick=no
chosen=()
for a in "$@"; do
  case "$a" in
    --quick) quick=yes ;;
    results|loss|dropout|robots|noise|generalization|general|shaping|observation|pictures|plots) chosen+=("$a") ;;
    *) echo "reproduce: unknown argument '$a' (experiments: results loss dropout robots noise generalization general shaping observation pictures plots; option --quick)" >&2; exit 2 ;;
  esac
done
[ ${#chosen[@]} -gt 0 ] || chosen=(results loss dropout robots noise generalization general pictures plots)
"$MAPLESS_ROOT/deploy/install-deps.sh" > /dev/null
echo "reproduce: building" >&2
mapless_build > /dev/null
S="$MAPLESS_ROOT/deploy"
t0=$SECONDS
i=0
for e in "${chosen[@]}"; do
  i=$((i + 1))
  echo "reproduce: [$i/${#chosen[@]}] $e (elapsed $((SECONDS - t0)) s)" >&2
  case "$e" in
    results) if [ $quick = yes ]; then EPISODES=5 "$S/results.sh"; else "$S/results.sh"; fi ;;
    loss) "$S/sweeps/loss.sh" "$([ $quick = yes ] && echo 5 || echo 30)" ;;
    dropout) "$S/sweeps/dropout.sh" "$([ $quick = yes ] && echo 5 || echo 50)" ;;
    robots) "$S/sweeps/robots.sh" "$([ $quick = yes ] && echo 5 || echo 20)" ;;
    noise) "$S/sweeps/noise.sh" "$([ $quick = yes ] && echo 5 || echo 20)" ;;
    generalization) "$S/sweeps/generalization.sh" "$([ $quick = yes ] && echo 5 || echo 50)" ;;
    general) "$S/sweeps/general.sh" "$([ $quick = yes ] && echo 5 || echo 50)" ;;
    shaping) if [ $quick = yes ]; then "$S/sweeps/reward_shaping.sh" 5 1000000; else "$S/sweeps/reward_shaping.sh" 50 10000000; fi ;;
    observation) if [ $quick = yes ]; then "$S/sweeps/observation.sh" 5 1000000; else "$S/sweeps/observation.sh" 50 10000000; fi ;;
    pictures) "$S/pictures.sh" ;;
    plots) "$S/plots.sh" ;;
  esac
done
echo "reproduce: done in $((SECONDS - t0)) s; the README, docs/ and docs/results/ are regenerated (see git diff)" >&2
