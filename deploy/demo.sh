#!/usr/bin/env bash
# The main job, today: install, build, then
#   1. drive 2 laps on every shipped track with the simulator (pure pursuit), a picture each;
#   2. one 8-s head-to-head race of two lattice-planner agents on Spielberg (picture + video);
#   3. the quick preset: population synthesis (MO-CMA-ES over planner policies; population.csv,
#      Pareto front, near-optimal set, DPP subsets, figures) and the game trees of every DPP pair
#      on the simulator, solved with CFR+, into the regret dataset (out/quick/dataset/).
# Outputs go to out/. Later stages (trainer, DDS pipeline) extend this script.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2 --target gtos gtos-coordinator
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
echo "== population synthesis and game trees (quick preset)"
build/bin/gtos-coordinator run --config deploy/presets/quick.yaml --run-dir out/quick \
  --stages synthesize,enumerate || status=$?
echo "outputs: out/sim_*.png, out/race_Spielberg.{png,avi}, out/quick/ (population.csv, figures/, dataset/)"
exit $status
