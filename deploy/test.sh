#!/usr/bin/env bash
# Installs the dependencies, builds (Release, Ninja) and runs every test under CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/setup.sh --deploy-tests
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
ctest --test-dir build --output-on-failure -j2 --timeout 600
