#!/usr/bin/env bash
# Integration tests of the distributed pipeline with real processes on loopback DDS
# (issue 8). Every scenario compares its outputs bitwise with an in-process reference run of
# the same config:
# (population, dataset and model; the model comes from a gtos-trainer --watch process):
#   identical            2 workers, then 1 worker, vs the local executor
#   model                gtos monitor shows the running job (with stage metrics) and the workers; a
#                        client started after the run pulls the model from the bus: it verifies
#                        and equals the run's model file; a race client pulls the racer bundle and
#                        races it on a track the run never saw, with a video; a corrupt or foreign
#                        bundle is refused with one line
#   kill-worker          kill -9 one of two workers in the middle of enumeration
#   restart-coordinator  kill -9 the coordinator in the middle of enumeration, start it again:
#                        it resumes from its job store (no finished task recomputed, none stored twice)
#   late-worker          the only worker starts after the job was announced: it gets assets and work
#   bad-results          a worker sends one corrupt and one wrong-version result: both rejected, rerun
#   multihost            coordinator and a worker on "host" h1, a worker on h2 (network namespaces
#                        joined by a veth pair, unicast peers: deploy/netns/): the h2 worker does
#                        work; the link is cut while it holds a task → its task is leased again
#                        and the job completes with identical outputs (skips where namespaces
#                        cannot be made)
#   hostile              an uncredentialed peer announces jobs whose asset names leave the job
#                        folder (../, absolute, backslash, control bytes, duplicates, a non-hex id),
#                        an asset above the worker's size limit, a garbage spec and tasks of a job
#                        never announced: the worker refuses each (a TASK_FAILED that says why),
#                        writes nothing outside its cache and stays up; then a real run on that
#                        worker, while the peer sends results with out-of-range task ids, rejects
#                        them and gives identical outputs; a job store with an out-of-range stored
#                        task id is refused on resume with one line
#   hostile-bus          (issue 25) while a real run goes on, an uncredentialed peer (gtos_hostile_peer bus)
#                        forges a result for every lease it sees (the lease's task, attempt and
#                        worker id, another task's real payload), sends TASK_FAILED and garbage for
#                        tasks nobody leased it, announces a fake worker of 64 cores that never
#                        returns, and a twin of the honest worker's id that disposes its status;
#                        with --max-failures 0 and --lease-s 3 the run ends with the golden hashes, nothing of the
#                        peer's is stored or counted, the fake worker holds at most one lease at a
#                        time and is backed off, the honest worker is never taken for lost
#   lost-trainer         (issue 25) the trainer dies (SIGKILL) holding the train task; a new trainer
#                        starts: the task is leased again and the run ends with the golden hashes;
#                        with no trainer coming back, the job fails with one line after
#                        --lost-timeout-s
#   kill-trainer         (issue 25) gtos run, every stage (synthesize, enumerate, train, race,
#                        single): kill -9 of its trainer once in each; gtos run starts it again,
#                        the run ends with the golden hashes
#   secure               DDS Security on (deploy/security/make-security.sh, secure-loopback.xml):
#                        the pipeline runs between credentialed processes with identical outputs,
#                        while a worker without security and one with a foreign identity get no
#                        job, and forged results from such participants never reach the
#                        coordinator (control: the same forger with valid credentials does, and
#                        its results for tasks it was never leased are dropped)
# usage: pipeline_test.sh SCENARIO BIN_DIR DEPLOY_DIR DOMAIN
set -u
scenario=$1 bin=$2 deploy=$3 domain=$4
tests_dir=$(cd "$(dirname "$0")/.." && pwd)
tiny_cfg=$tests_dir/golden/tiny.yaml
work=$(mktemp -d "${TMPDIR:-/tmp}/gtos-dds-$scenario.XXXXXX")
export GTOS_DDS_DOMAIN=$domain
export CYCLONEDDS_URI="file://$deploy/dds/loopback.xml"
export GTOS_CACHE_DIR=$work/cache
pids=()
killtree() {  # killtree PID: the process and everything below it (a backgrounded `as` function is a
              # subshell -> timeout -> program: killing two levels left the program running)
  local c
  for c in $(pgrep -P "$1" 2>/dev/null); do killtree "$c"; done
  kill -9 "$1" 2>/dev/null
}
cleanup() {
  for p in "${pids[@]}"; do killtree "$p"; done
  pkill -9 -f -- "$work/" 2>/dev/null
  [[ -n ${GTOS_NETNS_PREFIX:-} ]] && bash "$deploy/netns/netns.sh" down
  wait 2>/dev/null
  if [[ ${keep:-0} == 0 ]]; then rm -rf "$work"; else echo "kept $work"; fi
}
trap cleanup EXIT
fail() { echo "FAIL [$scenario]: $*"; keep=1; for f in "$work"/*.log; do echo "--- $f"; tail -n 15 "$f"; done; exit 1; }

cat > "$work/config.yaml" <<'YAML'
run: {seed: 5, track: Spielberg}
synthesize: {generations: 2, population: 12, scenarios: 3, segment_s: 3.0, dpp_size: 2, eval_dpp_size: 2, d_near: 3.0}
enumerate: {segments: 3, horizon_s: 4.5, lidar_hz: 10.0}
train: {epochs: 20, hidden: [64]}
race: {lines: 1}
YAML
lut=$work/cache/spiral_lut.bin
coord() {  # coord RUN_DIR LOG [extra args]
  local dir=$1 log=$2; shift 2
  timeout 300 "$bin/gtos-coordinator" run --config "$work/config.yaml" --run-dir "$dir" --stages synthesize,enumerate,train,race \
    --deploy-dir "$deploy" "$@" >>"$log" 2>&1
}
coord_bg() {  # coord_bg RUN_DIR LOG [extra args]: in the background; sets $cpid (timeout's pid)
  local dir=$1 log=$2; shift 2
  timeout 300 "$bin/gtos-coordinator" run --config "$work/config.yaml" --run-dir "$dir" --stages synthesize,enumerate,train,race \
    --deploy-dir "$deploy" "$@" >>"$log" 2>&1 &
  cpid=$!; pids+=($cpid)
}
worker() {  # worker ID [extra args]: in the background; sets $wpid (timeout's pid)
  local id=$1; shift
  timeout 300 "$bin/gtos-worker" --threads 1 --id "$id" --cache "$work/cache/$id" "$@" >"$work/$id.log" 2>&1 &
  wpid=$!; pids+=($wpid)
}
trainer() {  # trainer [ENV=VALUE...]: gtos-trainer --watch in the background
  env "$@" timeout 300 "$bin/gtos-trainer" --watch --id trainer --cache "$work/cache/trainer" >"$work/trainer.log" 2>&1 &
  pids+=($!)
}
kill9() {  # kill -9 the program that `timeout` (pid $1) runs, and timeout
  pkill -9 -P "$1"; kill -9 "$1" 2>/dev/null; wait "$1" 2>/dev/null
}
same() {  # same DIR_A DIR_B [race]: population, dataset, model (and the race stage's games) bitwise equal
  local files=(population.csv synthesize/state.json dataset/regret_features.npy dataset/regret_targets.npy
               dataset/regret_aux.npy dataset/regret_meta.npy dataset/regret_dataset.json model/regret_mlp.gtosnn)
  if [[ ${3:-} == race ]]; then files+=(race/games.csv); fi
  for f in "${files[@]}"; do
    cmp -s "$1/$f" "$2/$f" || fail "$f differs between $1 and $2"
  done
}
report() { sed -n "s/.*\"$2\": \([0-9.e+-]*\).*/\1/p" "$1/executor_report.json"; }
# tiny_bg RUN_DIR LOG [extra args]: tests/golden/tiny.yaml over DDS (its outputs must be the golden
# hashes) in the background; sets $cpid.
tiny_bg() {
  local dir=$1 log=$2; shift 2
  timeout 300 "$bin/gtos-coordinator" run --config "$tiny_cfg" --run-dir "$dir" --stages synthesize,enumerate,train,race \
    --deploy-dir "$deploy" --executor dds "$@" >>"$log" 2>&1 &
  cpid=$!; pids+=($cpid)
}
golden_same() {  # golden_same RUN_DIR: its outputs are tests/data/pipeline_hashes.txt
  bash "$tests_dir/golden/pipeline_hashes.sh" check "$1" "$tests_dir/data/pipeline_hashes.txt" >"$work/golden.log" 2>&1 ||
    fail "$1 differs from the golden hashes: $(grep -m3 'DIFFERS\|FAIL' "$work/golden.log" | tr '\n' ' ')"
}
wait_log() {  # wait_log FILE REGEX SECONDS
  for _ in $(seq 1 $(($3 * 10))); do grep -q -- "$2" "$1" 2>/dev/null && return 0; sleep 0.1; done
  fail "no line /$2/ in $1 within $3 s"
}
enum_done() { sqlite3 "$1/jobs.sqlite" "select count(*) from results where job_id like '%/enumerate/0'" 2>/dev/null || echo 0; }
wait_enum() {  # wait_enum RUN_DIR N: until N enumerate results are stored
  for _ in $(seq 1 1200); do
    [[ $(enum_done "$1") -ge $2 ]] && return 0
    sleep 0.1
  done
  fail "enumeration did not reach $2 stored results"
}
if [[ $scenario == multihost ]]; then
  export GTOS_NETNS_PREFIX=gp$((RANDOM % 100000))
  msg=$(bash "$deploy/netns/netns.sh" check 2>&1) || { echo "SKIP: $msg"; unset GTOS_NETNS_PREFIX; exit 77; }
fi
command -v sqlite3 >/dev/null || { echo "SKIP: sqlite3 CLI missing (bash deploy/setup.sh installs it)"; exit 77; }

# The in-process reference (the scenarios on tests/golden/tiny.yaml compare with the golden hashes).
case $scenario in
  hostile-bus|lost-trainer|kill-trainer) ;;
  *) coord "$work/ref" "$work/ref.log" --executor local --workers 2 --quiet || fail "reference run failed" ;;
esac

case $scenario in
  identical)
    trainer; worker w1; worker w2
    coord "$work/two" "$work/two.log" --executor dds || fail "2-worker run failed"
    same "$work/ref" "$work/two" race
    for p in "${pids[@]}"; do pkill -TERM -P "$p"; done; wait 2>/dev/null; pids=()
    trainer; worker solo
    coord "$work/one" "$work/one.log" --executor dds || fail "1-worker run failed"
    same "$work/ref" "$work/one" race
    [[ $(report "$work/two" results_rejected) == 0 ]] || fail "unexpected rejected results"
    echo "tasks/s: 2 workers $(report "$work/two" tasks_per_s), 1 worker $(report "$work/one" tasks_per_s);" \
         "coordinator CPU ms/task: $(report "$work/two" coordinator_cpu_ms_per_task), $(report "$work/one" coordinator_cpu_ms_per_task)"
    ;;
  kill-worker)
    trainer; worker w1; victim=$wpid; worker w2
    coord_bg "$work/run" "$work/run.log" --executor dds --worker-timeout-s 3
    wait_enum "$work/run" 8
    kill9 "$victim"
    wait "$cpid" || fail "coordinator failed after a worker was killed"
    same "$work/ref" "$work/run" race
    grep -q "lost\|no heartbeat" "$work/run.log" || fail "the coordinator did not notice the lost worker"
    [[ $(report "$work/run" tasks_reassigned) -ge 1 ]] || fail "no task was leased again"
    ;;
  restart-coordinator)
    trainer; worker w1; worker w2
    coord_bg "$work/run" "$work/run.log" --executor dds
    wait_enum "$work/run" 12
    kill9 "$cpid"
    before=$(enum_done "$work/run")
    coord "$work/run" "$work/run2.log" --executor dds || fail "restarted coordinator failed"
    same "$work/ref" "$work/run" race
    resumed=$(report "$work/run" results_resumed_from_store)
    [[ $resumed -ge $before ]] || fail "resumed $resumed results, $before were stored before the kill"
    rows=$(sqlite3 "$work/run/jobs.sqlite" "select count(*), count(distinct task_id) from results where job_id like '%/enumerate/0'")
    rerun=$(sqlite3 "$work/run/jobs.sqlite" "select count(*) from tasks where job_id like '%/synthesize/%' and attempts > 1")
    [[ $rerun == 0 ]] || fail "$rerun synthesize tasks finished before the kill were run again"
    [[ $rows == "64|64" ]] || fail "enumerate results rows|distinct = $rows, expected 64|64"
    echo "resumed $resumed of 64 enumerate results after the restart ($before stored at the kill)"
    ;;
  late-worker)
    trainer
    coord_bg "$work/run" "$work/run.log" --executor dds
    sleep 4
    grep -q "(worker, .*joined" "$work/run.log" && fail "a worker joined before one was started"
    worker late
    wait "$cpid" || fail "coordinator failed with a late worker"
    same "$work/ref" "$work/run" race
    ls "$work/cache/late/assets" | grep -q . || fail "the late worker has no assets"
    ;;
  bad-results)
    trainer; worker w1 --fault corrupt:2; worker w2 --fault version:3
    coord "$work/run" "$work/run.log" --executor dds || fail "coordinator failed with bad results"
    same "$work/ref" "$work/run" race
    [[ $(report "$work/run" results_rejected) == 2 ]] || fail "rejected $(report "$work/run" results_rejected) results, expected 2"
    grep -q "does not match its SHA-256" "$work/run.log" || fail "the corrupt result was not named"
    grep -q "protocol version" "$work/run.log" || fail "the wrong-version result was not named"
    ;;
  model)
    trainer; worker w1
    coord_bg "$work/run" "$work/run.log" --executor dds
    wait_enum "$work/run" 2
    "$bin/gtos" monitor --once --json --wait 2 >"$work/monitor.json" 2>"$work/monitor.log" || fail "gtos monitor failed"
    grep -q '"job_id":"[0-9a-f]*/enumerate/0"' "$work/monitor.json" || fail "monitor does not show the enumerate job"
    grep -q '"subtree_tasks_per_tree"' "$work/monitor.json" || fail "monitor shows no stage metrics"
    grep -q '"worker_id":"w1"' "$work/monitor.json" || fail "monitor does not list worker w1"
    grep -q '"worker_id":"trainer","role":"trainer"\|"role":"trainer"' "$work/monitor.json" || fail "monitor does not list the trainer"
    wait "$cpid" || fail "run failed"
    same "$work/ref" "$work/run" race
    grep -q "published model 'regret_mlp'" "$work/trainer.log" || fail "the trainer did not publish the model"
    "$bin/gtos" pull-model --name regret_mlp --out "$work/pulled.gtosnn" --timeout 20 >"$work/pull.log" 2>&1 ||
      fail "pull-model failed"
    cmp -s "$work/pulled.gtosnn" "$work/run/model/regret_mlp.gtosnn" || fail "the pulled model differs from the run's"
    grep -q '"argmax_agreement"' "$work/pulled.gtosnn.json" || fail "the pulled sidecar has no metrics"
    "$bin/gtos" pull-model --name no_such_model --out "$work/none.gtosnn" --timeout 2 >"$work/none.log" 2>&1 &&
      fail "pulling a model nobody published succeeded"
    grep -q "no model named 'no_such_model'" "$work/none.log" || fail "no clear error for a missing model"
    [[ -e $work/none.gtosnn ]] && fail "a file was written for a missing model"
    # The racer bundle: a race client pulls it from the bus and races it on a track the run never
    # saw (Monza; the run raced Spielberg), against the Frenet planner, with a video.
    "$bin/gtos" pull-model --name racer --out "$work/racer.gtosracer" --timeout 20 >"$work/pull-racer.log" 2>&1 ||
      fail "pulling the racer bundle failed"
    cmp -s "$work/racer.gtosracer" "$work/run/model/racer.gtosracer" || fail "the pulled racer bundle differs from the run's"
    timeout 200 "$bin/gtos" race --pull racer --pull-timeout 20 --track "$deploy/tracks/Monza" --opp-planner frenet \
      --ego-s 20 --video "$work/racer.avi" --json >"$work/racer.json" 2>"$work/racer.log" || fail "the race client failed"
    grep -q '"track":"Monza"' "$work/racer.json" || fail "the race client did not race on Monza"
    grep -q '"decisions":\[{' "$work/racer.json" || fail "the race client printed no decision"
    [[ -s $work/racer.avi ]] || fail "the race client wrote no video"
    # A corrupt or foreign bundle is refused with one line, and no video is written.
    cp "$work/racer.gtosracer" "$work/corrupt.gtosracer"
    printf '\x01' | dd of="$work/corrupt.gtosracer" bs=1 seek=100 conv=notrunc 2>/dev/null
    for bad in "$work/corrupt.gtosracer" "$work/run/model/regret_mlp.gtosnn"; do
      "$bin/gtos" race --ego-racer "$bad" --track "$deploy/tracks/Monza" --opp-planner frenet --video "$work/bad.avi" \
        >"$work/bad-racer.log" 2>&1 && fail "a bad racer bundle ($bad) was raced"
      [[ $(grep -c . "$work/bad-racer.log") == 1 ]] || fail "the refusal of $bad is not one line: $(cat "$work/bad-racer.log")"
      grep -q "gtos: error: $bad" "$work/bad-racer.log" || fail "the refusal does not name $bad"
      [[ -e $work/bad.avi ]] && fail "a video was written for a bad bundle"
    done
    ;;
  multihost)
    ns="$deploy/netns/netns.sh"
    bash "$ns" up || fail "netns.sh up"
    unset CYCLONEDDS_URI  # netns.sh exec points each "host" at deploy/netns/netns.xml
    bash "$ns" exec h1 timeout 300 "$bin/gtos-trainer" --watch --id trainer --cache "$work/cache/trainer" >"$work/trainer.log" 2>&1 &
    pids+=($!)
    bash "$ns" exec h1 timeout 300 "$bin/gtos-worker" --threads 1 --id near --cache "$work/cache/near" >"$work/near.log" 2>&1 &
    pids+=($!)
    bash "$ns" exec h2 timeout 300 "$bin/gtos-worker" --threads 1 --id far --cache "$work/cache/far" >"$work/far.log" 2>&1 &
    pids+=($!)
    bash "$ns" exec h1 timeout 300 "$bin/gtos-coordinator" run --config "$work/config.yaml" --run-dir "$work/run" \
      --stages synthesize,enumerate,train --deploy-dir "$deploy" --executor dds --worker-timeout-s 3 >"$work/run.log" 2>&1 &
    cpid=$!; pids+=($cpid)
    far_done() { sqlite3 "$work/run/jobs.sqlite" "select count(*) from results where worker = 'far' and job_id like '%/enumerate/0'" 2>/dev/null || echo 0; }
    for _ in $(seq 1 1200); do [[ $(far_done) -ge 2 ]] && break; sleep 0.1; done
    [[ $(far_done) -ge 2 ]] || fail "the worker on h2 stored no enumerate results"
    bash "$ns" cut
    echo "cut the link after the h2 worker stored $(far_done) enumerate results"
    wait "$cpid" || fail "coordinator failed after the link cut"
    bash "$ns" restore
    same "$work/ref" "$work/run"
    grep -q "worker far sent no heartbeat\|worker far lost" "$work/run.log" || fail "the coordinator did not notice the cut"
    [[ $(report "$work/run" tasks_reassigned) -ge 1 ]] || fail "no task was leased again after the cut"
    echo "h2 worker stored $(far_done) enumerate results; $(report "$work/run" tasks_reassigned) task(s) leased again"
    ;;
  secure)
    plugins=${GTOS_DDS_SECURITY_LIBDIR:-/usr/lib/x86_64-linux-gnu/libddsc0debian}
    [[ -f $plugins/libdds_security_auth.so ]] || { echo "SKIP: no DDS Security plugins in $plugins"; exit 77; }
    sec=$work/sec
    bash "$deploy/security/make-security.sh" "$sec" >"$work/make-security.log" 2>&1 || fail "make-security.sh failed"
    secure_uri="file://$deploy/dds/secure-loopback.xml"
    as() {  # as DIR IDENTITY CMD...: run with DDS Security as that identity
      local d=$1 id=$2; shift 2
      env CYCLONEDDS_URI="$secure_uri" GTOS_DDS_SECURITY_DIR="$d" GTOS_DDS_IDENTITY="$id" "$@"
    }
    as "$sec" worker timeout 300 "$bin/gtos-worker" --threads 1 --id good --cache "$work/cache/good" >"$work/good.log" 2>&1 &
    pids+=($!)
    as "$sec" trainer timeout 300 "$bin/gtos-trainer" --watch --id trainer --cache "$work/cache/trainer" >"$work/trainer.log" 2>&1 &
    pids+=($!)
    timeout 300 "$bin/gtos-worker" --threads 1 --id plain --cache "$work/cache/plain" >"$work/plain.log" 2>&1 &
    pids+=($!)
    as "$sec/intruder" intruder timeout 300 "$bin/gtos-worker" --threads 1 --id intruder --cache "$work/cache/intruder" \
      >"$work/intruder.log" 2>&1 &
    pids+=($!)
    run_id=securetest
    job="$run_id/enumerate/0"
    timeout 280 "$bin/gtos_forge_results" "$job" 250 >"$work/forge-plain.log" 2>&1 &
    pids+=($!)
    as "$sec/intruder" intruder timeout 280 "$bin/gtos_forge_results" "$job" 250 >"$work/forge-intruder.log" 2>&1 &
    pids+=($!)
    as "$sec" coordinator timeout 300 "$bin/gtos-coordinator" run --config "$work/config.yaml" --run-dir "$work/run" \
      --stages synthesize,enumerate,train --deploy-dir "$deploy" --executor dds --run-id $run_id --max-failures 0 \
      >"$work/run.log" 2>&1 || fail "secured run failed (forged results got in?)"
    same "$work/ref" "$work/run"
    grep -q "forger" "$work/run.log" && fail "a forged result reached the coordinator"
    grep -q "worker plain\|worker intruder" "$work/run.log" && fail "an uncredentialed worker was seen by the coordinator"
    grep -q "job $run_id" "$work/plain.log" "$work/intruder.log" && fail "an uncredentialed worker read a job"
    [[ $(sqlite3 "$work/run/jobs.sqlite" "select count(*) from results where worker not in ('good', 'trainer')") == 0 ]] ||
      fail "results stored from another worker than the credentialed ones"
    # The model: a credentialed client pulls it; one without security, or with a foreign identity, cannot.
    as "$sec" client "$bin/gtos" pull-model --out "$work/pulled.gtosnn" --timeout 20 >"$work/pull.log" 2>&1 ||
      fail "the credentialed client could not pull the model"
    cmp -s "$work/pulled.gtosnn" "$work/run/model/regret_mlp.gtosnn" || fail "pulled model differs"
    "$bin/gtos" pull-model --out "$work/plain.gtosnn" --timeout 5 >"$work/pull-plain.log" 2>&1 &&
      fail "a client without security read the model"
    as "$sec/intruder" intruder "$bin/gtos" pull-model --out "$work/intruder.gtosnn" --timeout 5 >"$work/pull-intruder.log" 2>&1 &&
      fail "the intruder read the model"
    [[ -e $work/plain.gtosnn || -e $work/intruder.gtosnn ]] && fail "a model file was written for an uncredentialed client"
    # Control: with valid credentials the same forger's results reach the coordinator (the
    # assertions above can fail); they are for tasks it was never leased, so they are dropped and
    # the run goes on (issue 25).
    as "$sec" worker timeout 200 "$bin/gtos_forge_results" "$job" 180 >"$work/forge-good.log" 2>&1 &
    pids+=($!)
    rm -rf "$work/run2"
    as "$sec" coordinator timeout 300 "$bin/gtos-coordinator" run --config "$work/config.yaml" --run-dir "$work/run2" \
      --stages synthesize,enumerate --deploy-dir "$deploy" --executor dds --run-id $run_id --max-failures 0 \
      >"$work/run2.log" 2>&1 || fail "control: a credentialed forger of unleased results aborted the run"
    grep -q "dropped the result of task [0-9]* from 'forger' .*: it holds no lease of that task" "$work/run2.log" ||
      fail "control: the coordinator did not see the credentialed forger"
    ;;
  hostile)
    worker w1 --max-asset-mib 1
    timeout 120 "$bin/gtos_hostile_peer" worker w1 "$work" 60 >"$work/peer.log" 2>&1 ||
      fail "the worker did not refuse every hostile job: $(grep -c MISSING "$work/peer.log") missing"
    pgrep -P "$wpid" >/dev/null || fail "the worker died under hostile input"
    escaped=$(find "$work" -name 'escape-*' 2>/dev/null)
    [[ -z $escaped ]] || fail "files written outside the job folder: $escaped"
    [[ -z $(find "$work/cache/w1" -type f -size +1024k 2>/dev/null) ]] || fail "the worker stored an asset above its limit"
    grep -q "refusing job hostile/rel/0: asset name '../../../../escape-rel' has a '..' component" "$work/w1.log" ||
      fail "the worker's log does not say why it refused the traversal job"
    trainer
    run_id=hostiletest
    timeout 280 "$bin/gtos_hostile_peer" results $run_id "$run_id/enumerate/0" 250 >"$work/peer-results.log" 2>&1 &
    pids+=($!)
    coord "$work/run" "$work/run.log" --executor dds --run-id $run_id || fail "the run failed beside a hostile peer"
    same "$work/ref" "$work/run" race
    grep -q "dropped the result of task 4000000000 from 'hostile' (participant [0-9a-f]*...): task id out of range" "$work/run.log" ||
      fail "out-of-range results were not dropped by name"
    [[ $(report "$work/run" results_rejected) == 0 ]] || fail "out-of-range results were counted against a task"
    # A damaged job store: a stored enumerate result under a task id the job does not have.
    cp "$work/run/jobs.sqlite" "$work/jobs.good"
    cp -r "$work/run/dataset" "$work/dataset.good"
    sqlite3 "$work/run/jobs.sqlite" "insert into results select job_id, 99999, inputs_sha256, result, sha256, seal, worker,
      attempt, 0 from results where job_id like '%/enumerate/0' limit 1" || fail "could not damage the store"
    rm -rf "$work/run/dataset"
    coord "$work/run" "$work/resume.log" --executor dds --run-id $run_id && fail "a run resumed from a damaged store"
    grep -q "has task id 99999, outside the job's 64 tasks (the store is damaged; use a new --run-dir)" "$work/resume.log" ||
      fail "the damaged store was not named: $(tail -n 2 "$work/resume.log")"
    # An edited result whose SHA-256 column was recomputed: refused by its seal (issue 25).
    cp "$work/jobs.good" "$work/run/jobs.sqlite"
    sqlite3 "$work/run/jobs.sqlite" "update results set result = X'00', sha256 = '$(printf '\x00' | sha256sum | cut -d' ' -f1)'
      where job_id like '%/enumerate/0' and task_id = 3" || fail "could not edit the store"
    timeout 120 "$bin/gtos-coordinator" run --config "$work/config.yaml" --run-dir "$work/run" --stages enumerate \
      --deploy-dir "$deploy" --executor dds --run-id $run_id >"$work/edited.log" 2>&1 && fail "a run resumed from an edited store"
    grep -q "stored result of $run_id/enumerate/0 task 3 does not match its seal" "$work/edited.log" ||
      fail "the edited result was not refused: $(tail -n 1 "$work/edited.log")"
    cp "$work/jobs.good" "$work/run/jobs.sqlite"
    rm -rf "$work/run/dataset" && cp -r "$work/dataset.good" "$work/run/dataset"
    # Inputs changed between start and resume (issue 25): never reused. The track: the synthesis
    # state made on the old track is refused, the race job's stored results are computed again.
    mkdir -p "$work/deploy2/tracks" && cp -r "$deploy/tracks/Spielberg" "$work/deploy2/tracks/"
    sed -i '10s/;8\.0000000;/;7.9000000;/' "$work/deploy2/tracks/Spielberg/Spielberg_raceline.csv"
    cmp -s "$deploy/tracks/Spielberg/Spielberg_raceline.csv" "$work/deploy2/tracks/Spielberg/Spielberg_raceline.csv" &&
      fail "could not edit the race line"
    recompute() {  # recompute LOG STAGES [args]: the stage recomputes its job, saying why
      local log=$1 stages=$2; shift 2
      timeout 300 "$bin/gtos-coordinator" run --config "$work/config.yaml" --run-dir "$work/run" --stages "$stages" \
        --executor dds --run-id $run_id "$@" >"$log" 2>&1 || fail "$stages after an input change failed: $(tail -n 1 "$log")"
      [[ $(report "$work/run" results_recomputed) -ge 1 ]] || fail "$stages reused results after an input change"
      [[ $(report "$work/run" results_resumed_from_store) == 0 ]] || fail "$stages resumed stored results after an input change"
    }
    timeout 60 "$bin/gtos-coordinator" run --config "$work/config.yaml" --run-dir "$work/run" --stages synthesize \
      --executor dds --run-id $run_id --deploy-dir "$work/deploy2" >"$work/track-synth.log" 2>&1 && fail "synthesis resumed on another track"
    grep -q "state.json: computed with other inputs than now (asset 'track/Spielberg/Spielberg_raceline.csv' changed); delete" "$work/track-synth.log" ||
      fail "the synthesis state of another track was not refused: $(tail -n 1 "$work/track-synth.log")"
    recompute "$work/track-race.log" race --deploy-dir "$work/deploy2"
    grep -q "$run_id/race.*: stored with other inputs than now (asset 'track/Spielberg/Spielberg_raceline.csv' changed); its [0-9]* stored result(s) are discarded" "$work/track-race.log" ||
      fail "the race job did not say why it was computed again"
    # The population (as a rerun synthesize stage rewrites it, hash recorded): the train job again.
    awk -F, -v OFS=, 'NR == 2 { $14 = "0.5" } 1' "$work/run/population.csv" >"$work/pop" && mv "$work/pop" "$work/run/population.csv"
    sed -i "s/^[0-9a-f]*  population.csv\$/$(sha256sum "$work/run/population.csv" | cut -d' ' -f1)  population.csv/" "$work/run/hashes.sha256"
    recompute "$work/pop-train.log" train --deploy-dir "$deploy"
    grep -q "$run_id/train/0: stored with other inputs than now (asset 'population.csv' changed)" "$work/pop-train.log" ||
      fail "the train job did not say the population changed"
    # The build's results semantics (a store and a state written by another version).
    sqlite3 "$work/run/jobs.sqlite" "update jobs set semantics = 0, inputs_sha256 = 'old' where job_id = '$run_id/train/0'"
    recompute "$work/sem-train.log" train --deploy-dir "$deploy"
    grep -q "$run_id/train/0: stored with other inputs than now (the build's results-semantics version changed from 0 to" "$work/sem-train.log" ||
      fail "the train job did not say the build changed"
    sed -i 's/"results_semantics": *[0-9]*/"results_semantics": 0/' "$work/run/synthesize/inputs.json"
    timeout 60 "$bin/gtos-coordinator" run --config "$work/config.yaml" --run-dir "$work/run" --stages synthesize \
      --executor dds --run-id $run_id --deploy-dir "$deploy" >"$work/sem-synth.log" 2>&1 && fail "synthesis resumed a state of another build"
    grep -q "state.json: computed by a build of results-semantics version 0, this one is" "$work/sem-synth.log" ||
      fail "the synthesis state of another build was not refused: $(tail -n 1 "$work/sem-synth.log")"
    ;;
  hostile-bus)
    trainer; worker w1
    run_id=hostilebus
    tiny_bg "$work/run" "$work/run.log" --run-id $run_id --max-failures 0 --lease-s 3
    wait_log "$work/run.log" "worker w1 (worker" 60  # the twin comes after the honest worker's id is bound
    timeout 280 "$bin/gtos_hostile_peer" bus $run_id w1 260 "$work/peer.txt" >"$work/peer.log" 2>&1 &
    peer=$!; pids+=($peer)
    wait "$cpid" || fail "the run failed beside a hostile peer (aborted by it?)"
    kill -TERM "$peer"; wait "$peer"
    golden_same "$work/run"
    count() { sed -n "s/^$1 //p" "$work/peer.txt"; }
    [[ $(count forged) -ge 10 ]] || fail "the peer forged only $(count forged) lease results (the test tests nothing)"
    [[ $(count unleased) -ge 10 ]] || fail "the peer sent only $(count unleased) unleased results"
    [[ $(count fake_assignments) -ge 1 ]] || fail "the fake 64-core worker was never leased a task (the test tests nothing)"
    [[ $(count fake_assignments) -le 8 ]] || fail "the fake 64-core worker was leased $(count fake_assignments) tasks"
    [[ $(sqlite3 "$work/run/jobs.sqlite" "select count(*) from results where worker not in ('w1', 'trainer')") == 0 ]] ||
      fail "results stored from another worker than w1 and the trainer"
    grep -q "dropped the result of task [0-9]* from 'w1' (participant [0-9a-f]*...): sent by another participant than the lease holder's" "$work/run.log" ||
      fail "the forged lease results were not dropped by name"
    grep -q "from 'replayer' .*: it holds no lease of that task" "$work/run.log" || fail "the unleased results were not dropped by name"
    grep -q "worker id 'w1' is announced by a second participant" "$work/run.log" || fail "the twin of w1 was not noticed"
    grep -q "worker w1 lost liveliness\|worker w1 sent no heartbeat" "$work/run.log" && fail "another participant's disposal made w1 look lost"
    grep -q "on worker fake64 expired after 3 s; leasing them to another worker as well, and none to fake64 for" "$work/run.log" ||
      fail "the fake worker's expired lease was not noticed"
    [[ $(report "$work/run" results_dropped) -ge 20 ]] || fail "only $(report "$work/run" results_dropped) results dropped"
    [[ $(report "$work/run" results_rejected) == 0 ]] || fail "results were rejected (counted against a task)"
    [[ $(grep -c "dropped the result" "$work/run.log") -le 20 ]] || fail "dropped results were logged more than once per sender and job"
    echo "peer: $(tr '\n' ' ' <"$work/peer.txt"); coordinator: $(report "$work/run" results_dropped) dropped, $(report "$work/run" leases_expired) leases expired"
    ;;
  lost-trainer)
    worker w1; worker w2
    targs=(--watch --cache "$work/cache/trainer")
    timeout 300 "$bin/gtos-trainer" "${targs[@]}" --id trainer --fault die:1 >"$work/trainer1.log" 2>&1 &
    t1=$!; pids+=($t1)
    tiny_bg "$work/run" "$work/run.log" --run-id losttrainer
    wait "$t1" 2>/dev/null
    grep -q "injecting fault 'die': SIGKILL at the start of losttrainer/train/0" "$work/trainer1.log" ||
      fail "the trainer did not die holding the train task: $(tail -n 2 "$work/trainer1.log")"
    timeout 300 "$bin/gtos-trainer" "${targs[@]}" --id trainer >"$work/trainer2.log" 2>&1 &
    t2=$!; pids+=($t2)
    wait "$cpid" || fail "the run failed after its trainer was lost"
    kill9 "$t2"
    golden_same "$work/run"
    grep -q "worker trainer lost liveliness\|worker trainer sent no heartbeat" "$work/run.log" || fail "the lost trainer was not noticed"
    grep -q "leasing 1 task(s) of worker trainer again (lost)" "$work/run.log" || fail "the train task was not leased again"
    [[ $(sqlite3 "$work/run/jobs.sqlite" "select attempts from tasks where job_id = 'losttrainer/train/0'") == 2 ]] ||
      fail "the train task was not leased twice"
    # No trainer comes back: the train job fails with one line, and says what to do.
    timeout 120 "$bin/gtos-trainer" "${targs[@]}" --id trainer3 --fault die:1 >"$work/trainer3.log" 2>&1 &
    pids+=($!)
    timeout 120 "$bin/gtos-coordinator" run --config "$tiny_cfg" --run-dir "$work/run" --stages train --deploy-dir "$deploy" \
      --executor dds --run-id losttrainer2 --lost-timeout-s 5 >"$work/lost.log" 2>&1 && fail "a train job without a trainer succeeded"
    grep -q "gtos-coordinator: error: losttrainer2/train/0: the trainer trainer3 holding its task(s) was lost and no trainer came back within 5 s" "$work/lost.log" ||
      fail "the lost trainer's job did not fail with its one line: $(tail -n 1 "$work/lost.log")"
    ;;
  kill-trainer)
    "$bin/gtos" run --config "$tiny_cfg" --run-dir "$work/run" --workers 2 --deploy-dir "$deploy" \
      --stages synthesize,enumerate,train,race,single >"$work/gtosrun.log" 2>&1 &
    gpid=$!; pids+=($gpid)
    store=$work/run/jobs.sqlite
    for stage in synthesize enumerate train race single; do
      for _ in $(seq 1 3000); do  # until the stage's first job is in the store
        [[ $(sqlite3 "$store" "select count(*) from jobs where job_id like '%/$stage/%'" 2>/dev/null || echo 0) -ge 1 ]] && break
        kill -0 "$gpid" 2>/dev/null || fail "gtos run ended before the $stage stage: $(tail -n 3 "$work/gtosrun.log")"
        sleep 0.05
      done
      t=""
      for _ in $(seq 1 200); do t=$(pgrep -f -- "gtos-trainer .*--parent-pid $gpid( |\$)" | head -n 1); [[ -n $t ]] && break; sleep 0.05; done
      [[ -n $t ]] || fail "no trainer of gtos run to kill in the $stage stage"
      kill -9 "$t"
      echo "killed the trainer (pid $t) in the $stage stage"
    done
    wait "$gpid" || fail "gtos run failed after its trainer was killed in every stage: $(tail -n 3 "$work/gtosrun.log")"
    golden_same "$work/run"
    [[ $(grep -c "gtos run: the trainer (pid [0-9]*) was killed by Killed; starting it again" "$work/gtosrun.log") -ge 5 ]] ||
      fail "gtos run did not restart its trainer after each kill: $(grep -c 'starting it again' "$work/gtosrun.log") restarts"
    [[ -s $work/run/single/report.json ]] || fail "the single stage wrote no report"
    ;;
  *) echo "unknown scenario $scenario"; exit 2 ;;
esac
echo "PASS [$scenario]"
