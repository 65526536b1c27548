#!/usr/bin/env python3
"""Summary of tests/bench/h2h_opponents.sh: per opponent kind, the share of races that end in a
collision (any car, car-car or wall), how often the opponent overtakes the ego, and the mean final
gap (ego minus opponent, m), overall and by start mode and track, with a Wilson 95 % interval for
the collision rate."""
import collections
import json
import math
import sys


def wilson(k, n, z=1.96):
    if n == 0:
        return (float("nan"), float("nan"))
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (c - h, c + h)


def row(label, rs):
    n = len(rs)
    col = sum(1 for r in rs if r["race"]["ego"]["collision"] or r["race"]["opp"]["collision"])
    car = sum(1 for r in rs if r["race"]["ego"]["collision_kind"] == "car")
    ego_wall = sum(1 for r in rs if r["race"]["ego"]["collision_kind"] == "wall")
    opp_wall = sum(1 for r in rs if r["race"]["opp"]["collision_kind"] == "wall")
    opp_ot = sum(1 for r in rs if r["race"]["opp"]["overtakes"] > 0)
    ego_ot = sum(1 for r in rs if r["race"]["ego"]["overtakes"] > 0)
    opp_ahead = sum(1 for r in rs if r["race"]["gap_m"] < 0)
    lo, hi = wilson(col, n)
    gap = sum(r["race"]["gap_m"] for r in rs) / n if n else float("nan")
    print(f"  {label:<24} n={n:4d}  collision {col:4d} = {100 * col / n:5.1f} % [{100 * lo:4.1f}, {100 * hi:4.1f}]"
          f"  (car-car {car}, ego wall {ego_wall}, opp wall {opp_wall})"
          f"  opp overtakes in {opp_ot}, ego in {ego_ot}; opp ahead at the end {opp_ahead}; mean gap {gap:+.2f} m")


def main():
    races = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
    kinds = sorted({r["kind"] for r in races})
    for kind in kinds:
        rs = [r for r in races if r["kind"] == kind]
        print(f"opponent {kind}:")
        row("all", rs)
        groups = collections.defaultdict(list)
        for r in rs:
            groups["mode " + r["mode"]].append(r)
            groups["track " + r["track"]].append(r)
            groups["agent " + r["agent"]].append(r)
        for k in sorted(groups):
            row(k, groups[k])


if __name__ == "__main__":
    main()
