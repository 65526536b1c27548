#!/usr/bin/env bash
# Head-to-head races of lattice-planner egos against the opponents of another kind
# (`gtos race --opp-planner frenet|pursuit`), paired: the same starts for both kinds.
#   tests/bench/h2h_opponents.sh [OUT.jsonl] [LINES] [DURATION] [TRACKS...]
# Per track: LINES start lines spread evenly along the planner line (skipped for every kind when
# the corridor there is too narrow for two cars side by side); per line four starts: side by side
# 0.7 m apart with the ego on the left and on the right, the opponent 4 m behind the ego, the
# opponent 4 m ahead; per start four ego agents (default.yaml and three other theta). Prints a
# summary (tests/bench/h2h_summary.py) and leaves one JSON line per race in OUT. KINDS="frenet"
# runs one kind only.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
gtos=${GTOS:-$root/build/bin/gtos}
out=${1:-/tmp/h2h_opponents.jsonl}
lines=${2:-10}
duration=${3:-40}
shift 3 || true
tracks=("$@")
[ ${#tracks[@]} -gt 0 ] || tracks=(Spielberg Oschersleben)
agents=$(mktemp -d)
trap 'rm -rf "$agents"' EXIT
cp "$root/deploy/agents/default.yaml" "$agents/default.yaml"
write_agent() {  # name gamma w_mc w_al w_hys w_do w_co w_v1 w_v2
  printf 'gamma: %s\nw_mc: %s\nw_al: %s\nw_hys: %s\nw_do: %s\nw_co: %s\nw_v1: %s\nw_v2: %s\n' "${@:2}" > "$agents/$1.yaml"
}
write_agent aggressive 1.0 3 3 5 3 1 10 2
write_agent restrained 0.8 5 5 10 10 10 1 10
write_agent middle 0.9 5 5 5 5 5 5 5
: > "$out"
for track in "${tracks[@]}"; do
  dir=$root/deploy/tracks/$track
  [ -d "$dir" ] || dir=$track
  # The planner line's length: progress of a solo lap is not needed, the sim JSON reports it.
  length=$("$gtos" sim --track "$dir" --laps 1 --time-limit 0.1 --json 2>/dev/null | python3 -c 'import json,sys; print(json.load(sys.stdin)["track_length_m"])' || true)
  for ((l = 0; l < lines; ++l)); do
    s=$(python3 -c "print(round($length * ($l + 0.5) / $lines, 2))")
    for mode in left right behind ahead; do
      case $mode in
        left) start=(--ego-s "$s" --side-by-side 0.7) ;;
        right) start=(--ego-s "$s" --side-by-side 0.7 --ego-right) ;;
        behind) start=(--ego-s "$s" --opp-s "$(python3 -c "print($s - 4.0)")") ;;
        ahead) start=(--ego-s "$s" --opp-s "$(python3 -c "print($s + 4.0)")") ;;
      esac
      for agent in default aggressive restrained middle; do
        results=()
        ok=1
        for kind in ${KINDS:-frenet pursuit}; do
          if r=$("$gtos" race --track "$dir" --ego "$agents/$agent.yaml" --opp-planner "$kind" "${start[@]}" \
                 --duration "$duration" --json 2>/dev/null); then
            results+=("$r")
          else
            ok=0  # an invalid start (too narrow, in a wall): skipped for both kinds
          fi
        done
        if [ $ok = 1 ]; then
          i=0
          for kind in ${KINDS:-frenet pursuit}; do
            printf '{"track":"%s","line":%d,"s":%s,"mode":"%s","agent":"%s","kind":"%s","race":%s}\n' \
              "$track" "$l" "$s" "$mode" "$agent" "$kind" "${results[$i]}" >> "$out"
            i=$((i + 1))
          done
        fi
      done
    done
  done
done
python3 "$root/tests/bench/h2h_summary.py" "$out"
