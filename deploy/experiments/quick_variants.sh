#!/usr/bin/env bash
# Issue 13's measurements: the quick preset (deploy/presets/quick.yaml) with single keys changed,
# each variant in its own run directory, then the tables from the runs' report.json by
# `gtos report` (several seeds of one variant: each seed's Δ and whether its sign holds).
#
#   deploy/experiments/quick_variants.sh OUT_DIR NAME KEY=VALUE... [-- STAGES]
#     e.g. quick_variants.sh runs/exp seg4_s1 run.seed=1 enumerate.horizon_s=12.0
# KEY is section.key of the preset (a key that is not in the preset is an error). The run goes to
# OUT_DIR/NAME (resumed if it exists), its log to OUT_DIR/NAME.log. Stages: default
# synthesize,enumerate,train,race.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
[[ $# -ge 2 ]] || { sed -n 2,10p "$0"; exit 2; }
out=$1 name=$2
shift 2
stages=synthesize,enumerate,train,race
bin=${GTOS_BIN:-$here/build/bin}   # the programs (a copy of build/bin lets a rebuild go on meanwhile)
mkdir -p "$out"
cfg="$out/$name.yaml"
cp "$here/deploy/presets/quick.yaml" "$cfg"
while [[ $# -gt 0 ]]; do
  if [[ $1 == -- ]]; then stages=$2; break; fi
  kv=$1 key=${1%%=*} value=${1#*=}
  section=${key%%.*} k=${key#*.}
  # The key's line inside its section (sections are top-level "name:" lines).
  line=$(awk -v s="$section:" -v k="  $k:" '$0 ~ "^"s {f=1; next} /^[a-z]/ {f=0} f && index($0, k) == 1 {print NR; exit}' "$cfg")
  [[ -n $line ]] || { echo "quick_variants.sh: error: $kv: no key '$k' in section '$section' of the quick preset" >&2; exit 2; }
  sed -i "${line}s|^\(  $k:\)[^#]*|\1 $value  |" "$cfg"
  shift
done
"$bin/gtos-coordinator" run --config "$cfg" --run-dir "$out/$name" --stages "$stages" --executor local \
  --workers 2 --deploy-dir "$here/deploy" >"$out/$name.log" 2>&1
"$bin/gtos" report "$out/$name" > "$out/$name.md"
echo "$name: done ($(grep -c . "$out/$name.md") lines of report in $out/$name.md)"
