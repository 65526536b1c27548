#!/usr/bin/env bash
# Before/after figures of the planner and simulator benchmarks in one run on one machine:
# f1tenth_gym's Simulator.step timed before and after (the host's speed of the day, to scale by),
# then NEW's and OLD's planner_bench and sim_bench (medians of 5), then the m = 4 game tree
# (5 runs NEW, 3 runs OLD; SKIP_TREE=1 leaves it out). Run it on an otherwise idle machine.
# The gym needs Debian's /usr/bin/python3 with python3-numba (docs/references.md#f1tenth_gym).
#   tests/bench/before_after.sh NEW_BIN_DIR OLD_BIN_DIR OUT_DIR
# OLD_BIN_DIR: the bin folder of a build of the commit to compare with (e.g. a clone of main).
set -uo pipefail
[[ $# -eq 3 ]] || { echo "usage: $0 NEW_BIN_DIR OLD_BIN_DIR OUT_DIR" >&2; exit 2; }
NEW=$1 OLD=$2 OUT=$3
for b in "$NEW" "$OLD"; do
  [[ -x $b/planner_bench && -x $b/sim_bench && -x $b/enumerate_bench ]] || { echo "$b: no planner_bench/sim_bench/enumerate_bench (build them first)" >&2; exit 2; }
done
mkdir -p "$OUT"
# The gym benchmark script: $GYM_BENCH, else where the development host keeps it next to the
# checkout (docs/references.md#f1tenth_gym).
GYM=${GYM_BENCH:-$(dirname "$0")/../../../shared/reference/f1tenth_gym/bench_f1tenth_gym.py}  # a path, not a citation
gym() {
  if [[ -f $GYM ]]; then
    NUMBA_CACHE_DIR=$(mktemp -d) timeout 300 /usr/bin/python3 "$GYM" --repo "$(dirname "$GYM")/checkout" --only b1,c1 --seconds 3 \
      --repeats 3 2>&1 | grep -E "^(b1|c1) "
  else
    echo "(no f1tenth_gym benchmark at $GYM: set GYM_BENCH)"
  fi
}
PF='BM_Segment8s$|BM_Segment8sFrenetOpponent|BM_Plan$|BM_PlanSpreadPoses|BM_PlanFootprint|BM_FResLidarStep'
SF='BM_Scan$|BM_WorldStepTwoCarsWithScans'
gym >"$OUT/gym_before.txt"
for tag in new old; do
  B=$NEW; [[ $tag == old ]] && B=$OLD
  "$B/planner_bench" --benchmark_filter="$PF" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
    --benchmark_format=json >"$OUT/planner_$tag.json" 2>/dev/null
  "$B/sim_bench" --benchmark_filter="$SF" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
    --benchmark_format=json >"$OUT/sim_$tag.json" 2>/dev/null
done
if [[ ${SKIP_TREE:-0} != 1 ]]; then
  "$NEW/enumerate_bench" --benchmark_filter=M4 --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
    --benchmark_format=json >"$OUT/tree_new.json" 2>/dev/null
  "$OLD/enumerate_bench" --benchmark_filter=M4 --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
    --benchmark_format=json >"$OUT/tree_old.json" 2>/dev/null
fi
gym >"$OUT/gym_after.txt"
python3 - "$OUT" <<'PY'
import json, os, sys
out = sys.argv[1]
rows = {}
for tag in ("old", "new"):
    for f in ("planner", "sim", "tree"):
        p = os.path.join(out, f"{f}_{tag}.json")
        if not os.path.exists(p):
            continue
        for b in json.load(open(p))["benchmarks"]:
            if b["name"].endswith("_median"):
                rows.setdefault(b["name"][:-7], {})[tag] = (b["cpu_time"], b["time_unit"], b.get("items_per_second", 0))
fmt = lambda x: f"{x[0]:10.3f} {x[1]} {x[2]:12.0f}/s" if x else "-"
for name, v in rows.items():
    print(f"{name:42s} before {fmt(v.get('old'))}   after {fmt(v.get('new'))}")
PY
cat "$OUT/gym_before.txt" "$OUT/gym_after.txt"
