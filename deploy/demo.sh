#!/usr/bin/env bash
# The main job: install, build, then
#   1. drive 2 laps on every shipped track with the simulator (pure pursuit), a picture each;
#   2. one 8-s head-to-head race of two lattice-planner agents on Spielberg (picture + video);
#   3. the offline pipeline with the quick preset, as separate processes on loopback DDS
#      (`gtos run`: coordinator, 2 workers, trainer): population synthesis (MO-CMA-ES over planner
#      policies; population.csv, Pareto front, near-optimal set, DPP subsets, figures), the game
#      trees of every DPP pair solved with CFR+ into the regret dataset, and the regret MLP
#      (out/quick/model/, figures/training_curve.png).
# Outputs go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2 --target gtos gtos-coordinator gtos-worker gtos-trainer
mkdir -p out
status=0
for track in deploy/tracks/*/; do
  name=$(basename "$track")
  echo "== sim $name"
  build/bin/gtos sim --track "$track" --laps 2 --json --render "out/sim_${name}.png" || status=$?
done
echo "== race on Spielberg"
build/bin/gtos race --track deploy/tracks/Spielberg --ego deploy/agents/default.yaml \
  --opp deploy/agents/default.yaml --opp-s 5 --duration 8 --json \
  --render out/race_Spielberg.png --video out/race_Spielberg.avi || status=$?
echo "== offline pipeline over DDS (quick preset): synthesize, enumerate, train, race, single (Tables 1 and 2 in out/quick/report.md)"
build/bin/gtos run --preset quick --workers 2 --run-dir out/quick || status=$?
echo "outputs: out/sim_*.png, out/race_Spielberg.{png,avi}, out/quick/ (report.md, population.csv, figures/, dataset/, model/, race/, race_Oschersleben/, single/)"
exit $status
