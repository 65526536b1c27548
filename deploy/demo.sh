#!/usr/bin/env bash
# The main job, today: install, build, then drive 2 laps on every shipped track with the
# simulator and write a picture of each run into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2 --target gtos
mkdir -p out
status=0
for track in deploy/tracks/*/; do
  name=$(basename "$track")
  echo "== $name"
  build/bin/gtos sim --track "$track" --laps 2 --json --render "out/sim_${name}.png" || status=$?
done
echo "pictures: out/sim_*.png"
exit $status
