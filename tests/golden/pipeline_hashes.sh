#!/usr/bin/env bash
# The same bytes on any host (issue 18): a tiny pipeline run in process (gtos-coordinator run
# --executor local, tests/golden/tiny.yaml, every stage) and the SHA-256s of its outputs —
# population, optimizer state, dataset, model, race games — against tests/data/pipeline_hashes.txt.
# A difference means the simulation path gives other numbers on this host or after a change.
#
# usage: pipeline_hashes.sh run    BIN_DIR DEPLOY_DIR RUN_DIR     runs the pipeline into RUN_DIR (fixture)
#        pipeline_hashes.sh check  RUN_DIR HASH_FILE              compares RUN_DIR's files with HASH_FILE
#        pipeline_hashes.sh update BIN_DIR DEPLOY_DIR HASH_FILE   runs it afresh and rewrites HASH_FILE
#                                                                 (also: ninja -C build update-pipeline-hashes)
# HASH_FILE records the build's results-semantics version (common/jobs/job.h; `gtos --version`):
# new hashes are recorded only with a new version (a coordinator resuming a run directory never
# reuses results stored under another version), and `check` needs the build's version recorded.
set -u
here=$(cd "$(dirname "$0")" && pwd)
files=(population.csv synthesize/state.json dataset/regret_features.npy dataset/regret_targets.npy
       dataset/regret_aux.npy dataset/regret_meta.npy dataset/regret_dataset.json model/regret_mlp.gtosnn
       race/games.csv)

run() {  # run BIN DEPLOY DIR
  local bin=$1 deploy=$2 dir=$3
  rm -rf "$dir"
  mkdir -p "$(dirname "$dir")"
  export GTOS_CACHE_DIR=${GTOS_CACHE_DIR:-$(dirname "$dir")/golden-cache}
  timeout 600 "$bin/gtos-coordinator" run --config "$here/tiny.yaml" --run-dir "$dir" \
    --stages synthesize,enumerate,train,race --executor local --workers 2 --deploy-dir "$deploy" --quiet \
    >"$dir.log" 2>&1 || { echo "FAIL: the tiny pipeline run failed:"; tail -n 5 "$dir.log"; exit 1; }
}

semantics() {  # semantics BIN_DIR: the build's results-semantics version
  "$1/gtos" --version | sed -n 's/.*(results semantics \([0-9]*\)).*/\1/p'
}
recorded_semantics() { sed -n 's/^# results semantics \([0-9]*\)$/\1/p' "$1"; }

hashes() {  # hashes DIR: "<sha256>  <file>" lines
  local dir=$1 f
  for f in "${files[@]}"; do
    [[ -f $dir/$f ]] || { echo "FAIL: $dir/$f missing (did the run finish?)" >&2; exit 1; }
    (cd "$dir" && sha256sum "$f")
  done
}

case ${1:-} in
  run) run "$2" "$3" "$4" ;;
  check)
    dir=$2 want=$3
    [[ -f $want ]] || { echo "FAIL: $want missing; record it with: bash $0 update build/bin deploy $want"; exit 1; }
    if [[ -n ${4:-} ]]; then  # check RUN_DIR HASH_FILE BIN_DIR: also the recorded results-semantics version
      [[ $(recorded_semantics "$want") == "$(semantics "$4")" ]] || {
        echo "FAIL: $want records results semantics '$(recorded_semantics "$want")', this build is $(semantics "$4"):"
        echo "  record the hashes of this version (ninja -C build update-pipeline-hashes)"; exit 1; }
    fi
    got=$(hashes "$dir") || exit 1
    bad=0
    while read -r sha f; do
      [[ -z ${sha:-} || $sha == \#* ]] && continue
      now=$(grep "  $f\$" <<<"$got" | cut -d' ' -f1)
      if [[ $now != "$sha" ]]; then
        echo "DIFFERS: $f: recorded ${sha:0:16}..., this host/build ${now:0:16}..."
        bad=1
      fi
    done <"$want"
    for f in "${files[@]}"; do grep -q "  $f\$" "$want" || { echo "NOT RECORDED: $f"; bad=1; }; done
    if [[ $bad != 0 ]]; then
      echo "FAIL: the tiny pipeline's outputs differ from $want. Either the simulation path gives other"
      echo "  numbers here (a library call that differs between hosts, compiler flags), or a change of"
      echo "  the stages changed them on purpose: then record the new hashes with"
      echo "  bash tests/golden/pipeline_hashes.sh update build/bin deploy tests/data/pipeline_hashes.txt"
      echo "  (or ninja -C build update-pipeline-hashes) and commit them with the change."
      exit 1
    fi
    echo "PASS: ${#files[@]} outputs of the tiny pipeline match $want"
    ;;
  update)
    bin=$2 deploy=$3 want=$4
    tmp=$(mktemp -d "${TMPDIR:-/tmp}/gtos-golden.XXXXXX")
    trap 'rm -rf "$tmp"' EXIT
    run "$bin" "$deploy" "$tmp/run"
    now=$(semantics "$bin")
    [[ -n $now ]] || { echo "FAIL: $bin/gtos --version names no results-semantics version"; exit 1; }
    if [[ -f $want && $(recorded_semantics "$want") == "$now" ]] &&
       ! diff -q <(grep -v '^#' "$want") <(hashes "$tmp/run") >/dev/null; then
      echo "FAIL: the outputs changed, but the results-semantics version is still $now: results stored by this"
      echo "  version's runs would be resumed as if they were the new ones. Bump kResultsSemanticsVersion in"
      echo "  common/jobs/job.h (with the reason in its commit), rebuild, and update again."
      exit 1
    fi
    {
      echo "# SHA-256s of the outputs of tests/golden/tiny.yaml run in process (gtos-coordinator run --executor local),"
      echo "# checked by ctest -R golden. Regenerate: ninja -C build update-pipeline-hashes"
      echo "# Recorded on $(uname -m) with $("$bin/gtos" --version 2>/dev/null | head -n1)."
      echo "# results semantics $now"
      hashes "$tmp/run"
    } >"$want.tmp" && mv "$want.tmp" "$want"
    echo "recorded $want"
    ;;
  raw)  # raw BIN DEPLOY DIR HASH_FILE: tiny_raw.yaml's outputs against the pre-issue-13 hashes
    bin=$2 deploy=$3 dir=$4 want=$5
    rm -rf "$dir"
    mkdir -p "$(dirname "$dir")"
    export GTOS_CACHE_DIR=${GTOS_CACHE_DIR:-$(dirname "$dir")/golden-cache}
    timeout 600 "$bin/gtos-coordinator" run --config "$here/tiny_raw.yaml" --run-dir "$dir" \
      --stages synthesize,enumerate,train --executor local --workers 2 --deploy-dir "$deploy" --quiet \
      >"$dir.log" 2>&1 || { echo "FAIL: the raw tiny pipeline run failed:"; tail -n 5 "$dir.log"; exit 1; }
    bad=0 n=0
    while read -r sha f; do
      [[ -z ${sha:-} || $sha == \#* ]] && continue
      n=$((n + 1))
      now=$(cd "$dir" && sha256sum "$f" | cut -d' ' -f1)
      [[ $now == "$sha" ]] || { echo "DIFFERS: $f: before issue 13 ${sha:0:16}..., now ${now:0:16}..."; bad=1; }
    done <"$want"
    [[ $bad == 0 && $n == 6 ]] || { echo "FAIL: raw units no longer reproduce the outputs before issue 13"; exit 1; }
    echo "PASS: raw units reproduce the $n outputs of the code before issue 13"
    ;;
  *) echo "usage: $0 run|check|update|raw ..."; exit 2 ;;
esac
