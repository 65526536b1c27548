#!/usr/bin/env bash
# The layering check on the source tree and this build must pass, and it must fail on a copy of
# the role folders into which a forbidden include (and a forbidden link) was put: the check can
# fail. usage: layering_test.sh SOURCE_DIR BUILD_DIR
set -u
src=$1 build=$2 here=$(dirname "$0")
out=$(bash "$here/check.sh" "$src" "$build") || { echo "$out"; echo "FAIL: the tree breaks the layering"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/common"
cp -r "$src/coordinator" "$src/worker" "$src/trainer" "$tmp/"
cp -r "$src/common/planner" "$tmp/common/"
echo '#include "coordinator/stages.h"' >>"$tmp/trainer/main.cc"
msg=$(bash "$here/check.sh" "$tmp") && { echo "FAIL: a trainer file including coordinator/ passed the check"; exit 1; }
grep -q "the role trainer includes the role coordinator" <<<"$msg" || { echo "FAIL: unclear message: $msg"; exit 1; }
cp "$src/trainer/main.cc" "$tmp/trainer/main.cc"
echo 'target_link_libraries(gtos-trainer PRIVATE gtos_coordinator_lib)' >>"$tmp/trainer/CMakeLists.txt"
msg=$(bash "$here/check.sh" "$tmp") && { echo "FAIL: the trainer linking gtos_coordinator_lib passed the check"; exit 1; }
grep -q "links gtos_coordinator_lib, a target of the role coordinator" <<<"$msg" || { echo "FAIL: unclear message: $msg"; exit 1; }
cp "$src/trainer/CMakeLists.txt" "$tmp/trainer/CMakeLists.txt"
echo '#include "common/dds/dds.h"' >>"$tmp/common/planner/rollout.cc"
msg=$(bash "$here/check.sh" "$tmp") && { echo "FAIL: the planner including common/dds passed the check"; exit 1; }
grep -q "common/planner includes the transport" <<<"$msg" || { echo "FAIL: unclear message: $msg"; exit 1; }
echo "PASS: the layering holds, and the check refuses a forbidden include and link"
