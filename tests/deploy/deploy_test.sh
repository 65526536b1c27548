#!/usr/bin/env bash
# Launching a cluster for real (issue 27): what the README's "Run a cluster" section tells a user
# to type, run here with the installed programs and no source tree.
#
#   install      cmake --install into a fresh prefix: the programs, share/gtos, the units (with
#                the prefix's paths; every file they name is installed; systemd-analyze verify)
#                and etc/gtos/gtos.env; with the checkout hidden (a tmpfs over it, in a mount
#                namespace of the test's own) `gtos run --preset quick` (its first stage) runs and
#                `gtos run --preset tiny` reproduces the golden hashes, on the shipped spiral table
#   package      bash deploy/package.sh BUILD_DIR: gtos_<version>_amd64.deb with computed Depends,
#                the programs, data, units, /etc/gtos/gtos.env as a conffile, maintainer scripts
#   root         a clean Debian bookworm root made with debootstrap (the fixture of host and
#                container; kept a week in WORK/base, downloads cached in WORK/debs, WORK/archives)
#   host         a fresh host: apt-get install ./gtos_*.deb in a copy of that root pulls the
#                dependencies and makes the gtos user; systemd-analyze verify (the root's own
#                systemd) passes on the installed units; three hosts (network namespaces,
#                deploy/netns/) run the units' own command lines from that root as the gtos user:
#                coordinator and trainer on h1, a worker on h2, one on h3, over cluster.xml; the
#                outputs match the golden hashes and both workers did work. The root holds no file
#                of the checkout and every program runs chrooted into it. Then an edited
#                gtos.env survives dpkg -i and dpkg -r; dpkg -P takes it.
#   container    deploy/container/build.sh builds the image with podman on a base image made from
#                the root (no registry); coordinator, trainer and two workers (the image's default
#                command) run as containers on one podman network with the Kubernetes manifest's
#                settings (uid 10001, read-only root, no capabilities) to the golden hashes.
#                Skips (77) saying exactly what failed where podman cannot run.
#   race-client  the README's two race-client lines, exactly as written, in two sessions with
#                CYCLONEDDS_URI and GTOS_DDS_DOMAIN unset: they meet on the default bus.
#
# usage: deploy_test.sh CASE SRC_DIR BUILD_DIR WORK_DIR       exit 0 pass, 1 fail, 77 skip
set -uo pipefail
case_=$1 SRC=$(cd "$2" && pwd) BUILD=$(cd "$3" && pwd) WORK=$4
mkdir -p "$WORK" && WORK=$(cd "$WORK" && pwd)
HASHES=$SRC/tests/data/pipeline_hashes.txt
MIRROR=${GTOS_DEBIAN_MIRROR:-http://deb.debian.org/debian}
say() { echo "deploy[$case_]: $*"; }
fail() { say "FAIL: $*"; exit 1; }
skip() { say "SKIP: $*"; exit 77; }
golden() { bash "$SRC/tests/golden/pipeline_hashes.sh" check "$1" "$HASHES"; }
need_root() { [[ $(id -u) == 0 ]] || skip "needs root (chroot, mounts, network namespaces)"; }
need() {  # need CMD PACKAGE: skip naming the install command when a tool is missing
  command -v "$1" >/dev/null || skip "$1 is missing (bash deploy/setup.sh --deploy-tests installs $2)"
}
deb_file() { ls "$BUILD"/gtos_*_amd64.deb 2>/dev/null | head -n 1; }
version() { sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$BUILD/CMakeCache.txt"; }
pids=()
killtree() {  # killtree PID: the process and all below it (timeout, env, setsid exec or fork)
  local c
  for c in $(pgrep -P "$1" 2>/dev/null); do killtree "$c"; done
  kill -9 "$1" 2>/dev/null
}
stop_all() { local p; for p in "${pids[@]}"; do killtree "$p"; done; wait 2>/dev/null; pids=(); }

case_install() {
  # Outside the checkout (and so outside a build folder in it), which will be hidden.
  local top p run f
  top=$(mktemp -d "${TMPDIR:-/tmp}/gtos-install.XXXXXX") || fail "mktemp"
  [[ $top != "$SRC"/* ]] || fail "$top is inside the checkout $SRC (set TMPDIR elsewhere)"
  trap 'rm -rf "$top"' EXIT
  p=$top/prefix run=$top/runs
  cmake --install "$BUILD" --prefix "$p" >"$WORK/install.log" 2>&1 || { tail -n 5 "$WORK/install.log"; fail "cmake --install"; }
  for f in bin/gtos bin/gtos-coordinator bin/gtos-worker bin/gtos-trainer share/gtos/presets/quick.yaml \
           share/gtos/presets/tiny.yaml share/gtos/tracks/Spielberg/Spielberg_map.yaml share/gtos/agents/default.yaml \
           share/gtos/dds/loopback.xml share/gtos/dds/cluster.xml share/gtos/dds/security.xml \
           share/gtos/security/make-security.sh share/gtos/k8s/gtos.yaml share/gtos/spiral_lut_v2.bin \
           lib/systemd/system/gtos-worker@.service lib/systemd/system/gtos-coordinator.service \
           lib/systemd/system/gtos-trainer.service lib/systemd/system/gtos-.service.d/sandbox.conf etc/gtos/gtos.env; do
    [[ -e $p/$f ]] || fail "the install has no $f"
  done
  [[ -x $p/share/gtos/security/make-security.sh ]] || fail "make-security.sh is not executable in the install"
  # The units name this prefix's files, and only files the install put there (besides the state
  # and cache folders systemd makes for them).
  local paths
  paths=$(grep -hv '^#' "$p"/lib/systemd/system/*.service | grep -oE '/[A-Za-z0-9_.@%-][A-Za-z0-9_./@%-]*' |
    grep -vE '^/(var|run)/' | sort -u)
  for f in $paths; do
    [[ $f == "$p"/* ]] || fail "a unit names $f, outside the install $p"
    [[ -e $f ]] || fail "a unit names $f, which the install did not put there"
  done
  say "the units name only installed files: $(echo $paths)"
  if command -v systemd-analyze >/dev/null; then
    local out
    cp "$p/lib/systemd/system/gtos-worker@.service" "$WORK/gtos-worker@0.service"
    out=$(cd "$WORK" && SYSTEMD_UNIT_PATH="$WORK:$p/lib/systemd/system:" systemd-analyze verify gtos-worker@0.service \
      gtos-coordinator.service gtos-trainer.service 2>&1)
    [[ -z $out ]] || fail "systemd-analyze verify on the installed units: $out"
    say "systemd-analyze verify: the installed units are clean"
  fi
  # With the checkout in place, the installed gtos looks in the install, not in the checkout.
  "$p/bin/gtos" run --preset no-such-preset >"$WORK/nopreset.log" 2>&1 && fail "a missing preset ran"
  grep -q "$p/share/gtos/presets" "$WORK/nopreset.log" || fail "the installed gtos does not look in $p/share/gtos: $(cat "$WORK/nopreset.log")"
  # With the checkout hidden: only the install is there.
  need_root
  command -v unshare >/dev/null || skip "unshare is missing (util-linux)"
  mkdir -p "$run/home"
  env -u CYCLONEDDS_URI GTOS_DDS_DOMAIN=230 HOME="$run/home" SRC="$SRC" P="$p" RUN="$run" \
    unshare --mount --propagation private bash -c '
      set -e
      mount -t tmpfs -o ro,size=1m gtos-hidden-checkout "$SRC"
      [ -z "$(ls -A "$SRC")" ]
      cd "$RUN"
      timeout 300 "$P/bin/gtos" run --preset quick --stages synthesize --run-dir quick --quiet >quick.log 2>&1
      timeout 300 "$P/bin/gtos" run --preset tiny --stages synthesize,enumerate,train,race --run-dir tiny --quiet >tiny.log 2>&1
      # The README'"'"'s bare-binaries cluster, on this one host (interface lo).
      export CYCLONEDDS_URI=file://$P/share/gtos/dds/cluster.xml GTOS_DDS_INTERFACE=lo GTOS_DDS_PEERS=127.0.0.1
      timeout 300 "$P/bin/gtos-trainer" --watch >bare-trainer.log 2>&1 & t=$!
      timeout 300 "$P/bin/gtos-worker" --threads 1 --id bare-1 >bare-w1.log 2>&1 & w1=$!
      timeout 300 "$P/bin/gtos-worker" --threads 1 --id bare-2 >bare-w2.log 2>&1 & w2=$!
      rc=0
      timeout 300 "$P/bin/gtos-coordinator" run --config "$P/share/gtos/presets/tiny.yaml" --run-dir bare --executor dds \
        --stages synthesize,enumerate,train,race >bare.log 2>&1 || rc=$?
      kill -TERM $t $w1 $w2; wait $t $w1 $w2 || true
      exit $rc
    ' || { tail -n 5 "$run"/*.log 2>/dev/null; fail "the installed tree did not run with the checkout hidden"; }
  [[ -s $run/quick/population.csv ]] || fail "gtos run --preset quick wrote no population"
  grep -q "$p/share/gtos/presets/quick.yaml" "$run/quick.log" || fail "gtos run did not use the installed quick preset"
  grep -q "CYCLONEDDS_URI=file://$p/share/gtos/dds/loopback.xml" "$run/tiny.log" ||
    fail "gtos run did not use the installed loopback.xml"
  [[ -z $(find "$run/home" -name 'spiral_lut*') ]] || fail "the installed programs built a spiral table (the shipped one was not used)"
  golden "$run/tiny" || fail "the installed programs' tiny pipeline differs from the golden hashes"
  golden "$run/bare" || fail "the installed programs' bare cluster differs from the golden hashes"
  [[ $(sqlite3 "$run/bare/jobs.sqlite" "select count(distinct worker) from results where worker like 'bare-%'") == 2 ]] ||
    fail "the bare cluster's two workers did not both work"
  say "PASS: the install in $p runs without the checkout (quick preset; gtos run and bare binaries to the golden hashes; shipped spiral table)"
}

case_package() {
  local deb d
  rm -f "$BUILD"/gtos_*.deb
  deb=$(bash "$SRC/deploy/package.sh" "$BUILD" 2>"$WORK/package.log") || { tail -n 20 "$WORK/package.log"; fail "deploy/package.sh"; }
  [[ $(basename "$deb") == "gtos_$(version)_amd64.deb" ]] || fail "package named $(basename "$deb"), expected gtos_$(version)_amd64.deb"
  dpkg-deb -c "$deb" | awk '{print $6}' >"$WORK/deb-files.txt" || fail "dpkg-deb -c $deb"
  local depends
  depends=$(dpkg-deb -f "$deb" Depends)
  say "Depends: $depends"
  for d in adduser libc6 libstdc++6 libddsc0debian libopencv-core406 libopencv-imgcodecs406 libopencv-videoio406 \
           libyaml-cpp0.7 libsqlite3-0 libssl3 libcholmod3; do
    tr ',' '\n' <<<"$depends" | sed 's/^ *//; s/ .*//' | grep -qxF "$d" || fail "Depends lacks $d (not computed by dpkg-shlibdeps?)"
  done
  for d in ./usr/bin/gtos ./usr/bin/gtos-coordinator ./usr/bin/gtos-worker ./usr/bin/gtos-trainer \
           ./usr/share/gtos/presets/tiny.yaml ./usr/share/gtos/dds/cluster.xml ./usr/share/gtos/spiral_lut_v2.bin \
           ./usr/share/gtos/tracks/Monza/Monza_map.png ./usr/share/gtos/security/make-security.sh \
           ./usr/lib/systemd/system/gtos-worker@.service ./usr/lib/systemd/system/gtos-coordinator.service \
           ./usr/lib/systemd/system/gtos-trainer.service ./usr/lib/systemd/system/gtos-.service.d/sandbox.conf \
           ./etc/gtos/gtos.env ./usr/share/doc/gtos/copyright; do
    grep -qx -- "$d" "$WORK/deb-files.txt" || fail "the package lacks $d"
  done
  if grep -q "/usr/local" "$WORK/deb-files.txt"; then fail "the package installs into /usr/local"; fi
  local ctl=$WORK/deb-control
  rm -rf "$ctl" && dpkg-deb -e "$deb" "$ctl"
  [[ $(cat "$ctl/conffiles") == /etc/gtos/gtos.env ]] || fail "conffiles: $(cat "$ctl/conffiles")"
  for d in postinst prerm postrm; do [[ -x $ctl/$d ]] || fail "the package has no executable $d"; done
  grep -qE "adduser .*--system .*gtos" "$ctl/postinst" || fail "postinst makes no gtos system user"
  if grep -qE "systemctl (enable|start)|deb-systemd-helper" "$ctl/postinst"; then fail "postinst enables or starts units"; fi
  # The image the manifest names is the one deploy/container/build.sh tags from this package.
  [[ $(grep -c "image: gtos:$(version)\$" "$SRC/deploy/k8s/gtos.yaml") == 3 ]] ||
    fail "deploy/k8s/gtos.yaml does not name gtos:$(version) in its three pods"
  say "PASS: $deb"
}

case_root() {
  need_root
  need debootstrap debootstrap
  local base=$WORK/base t0=$SECONDS
  if [[ -f $WORK/base.ok && -n $(find "$WORK/base.ok" -mtime -7) && -x $base/usr/bin/apt-get ]]; then
    say "PASS: reusing $base (made $(cat "$WORK/base.ok"))"
    exit 0
  fi
  rm -rf "$base" "$WORK/base.ok"
  mkdir -p "$WORK/debs"
  timeout 900 debootstrap --variant=minbase --cache-dir="$WORK/debs" bookworm "$base" "$MIRROR" >"$WORK/debootstrap.log" 2>&1 ||
    { tail -n 10 "$WORK/debootstrap.log"; fail "debootstrap bookworm from $MIRROR"; }
  # A host's usual sources: the release, its updates and the security archive.
  {
    echo "deb $MIRROR bookworm main"
    echo "deb $MIRROR bookworm-updates main"
    if [[ $MIRROR == */debian ]]; then echo "deb ${MIRROR}-security bookworm-security main"; fi
  } >"$base/etc/apt/sources.list"
  rm -f "$base"/var/cache/apt/archives/*.deb
  date -u +%FT%TZ >"$WORK/base.ok"
  say "PASS: debootstrap made $base in $((SECONDS - t0)) s ($(du -sh "$base" | cut -f1))"
}

# Refuses to go on (before an rm -rf) if ROOT's /dev or /proc is mounted here.
no_mounts() {
  local m
  for m in "$1/dev" "$1/proc" "$1/var/cache/apt/archives"; do
    if mountpoint -q "$m" 2>/dev/null; then fail "$m is mounted in this namespace; not removing $1"; fi
  done
}

# in_root_ns ROOT CMD...: CMD in a mount namespace of its own where ROOT has /proc, /dev and the
# shared apt archive: nothing stays mounted when it ends, however it ends.
in_root_ns() {
  local root=$1; shift
  mkdir -p "$WORK/archives/partial"
  ROOT=$root ARCHIVES=$WORK/archives unshare --mount --propagation private bash -c '
    set -e
    mount -t proc proc "$ROOT/proc"
    mount --rbind /dev "$ROOT/dev"
    mount --bind "$ARCHIVES" "$ROOT/var/cache/apt/archives"
    cp /etc/resolv.conf "$ROOT/etc/resolv.conf"
    exec "$@"' bash "$@"
}

case_host() {
  need_root
  local deb root=$WORK/host t0=$SECONDS n out
  deb=$(deb_file)
  [[ -n $deb ]] || fail "no package in $BUILD (the package test makes it)"
  [[ -x $WORK/base/usr/bin/apt-get ]] || fail "no Debian root in $WORK/base (the root test makes it)"
  no_mounts "$root"
  rm -rf "$root" && cp -a "$WORK/base" "$root"
  [[ ! -e $root$SRC && ! -e $root$BUILD ]] || fail "the root holds the checkout's path"
  cp "$deb" "$root/tmp/"
  # The host as a user gets it (with systemd), then the package with apt.
  in_root_ns "$root" bash -c '
    export DEBIAN_FRONTEND=noninteractive
    chroot "$ROOT" apt-get update -qq
    chroot "$ROOT" apt-get install -y -qq --no-install-recommends systemd
    chroot "$ROOT" sh -c "apt-get install -y --no-install-recommends /tmp/gtos_*_amd64.deb"
  ' >"$WORK/host-apt.log" 2>&1 || { tail -n 15 "$WORK/host-apt.log"; fail "apt-get install ./gtos_*.deb in the fresh root"; }
  n=$(sed -n 's/.* \([0-9]*\) newly installed.*/\1/p' "$WORK/host-apt.log" | tail -n 1)
  say "apt-get install ./$(basename "$deb"): $n packages installed with it, $((SECONDS - t0)) s with systemd"
  out=$(chroot "$root" dpkg-query -W -f='${Package} ${Status}\n' libddsc0debian libopencv-videoio406 libyaml-cpp0.7 adduser gtos)
  [[ $(grep -c "install ok installed" <<<"$out") == 5 ]] || fail "apt did not install the dependencies: $out"
  chroot "$root" getent passwd gtos >/dev/null || fail "no gtos user after the install"
  [[ $(chroot "$root" stat -c %U /var/lib/gtos) == gtos ]] || fail "/var/lib/gtos is not the gtos user's"
  chroot "$root" dpkg-query -W -f='${Conffiles}\n' gtos | grep -q "/etc/gtos/gtos.env" || fail "/etc/gtos/gtos.env is not a conffile"
  # systemd-analyze verify with the root's own systemd on the installed units; a broken copy fails.
  out=$(in_root_ns "$root" chroot "$root" systemd-analyze verify gtos-worker@0.service gtos-coordinator.service \
    gtos-trainer.service 2>&1) || fail "systemd-analyze verify: $out"
  [[ -z $out ]] || fail "systemd-analyze verify: $out"
  sed 's|^ExecStart=/usr/bin/gtos-worker|ExecStart=/usr/bin/gtos-wrker|' "$root/usr/lib/systemd/system/gtos-worker@.service" \
    >"$root/etc/systemd/system/gtos-broken@.service"
  in_root_ns "$root" chroot "$root" systemd-analyze verify gtos-broken@0.service >/dev/null 2>&1 &&
    fail "control: systemd-analyze verify passed a unit whose program does not exist"
  rm -f "$root/etc/systemd/system/gtos-broken@.service"
  say "systemd-analyze verify: the installed units are clean (a broken copy is not)"
  # The three hosts, in a mount namespace that holds the root's mounts and the network namespaces.
  in_root_ns "$root" bash "$0" host-cluster "$SRC" "$BUILD" "$WORK" || exit $?
  # The conffile and the maintainer scripts: an edited gtos.env survives a reinstall and a
  # remove; purge takes it; the gtos user stays (Debian keeps system users).
  echo "GTOS_DDS_PEERS=edited.example.org" >>"$root/etc/gtos/gtos.env"
  in_root_ns "$root" bash -c '
    chroot "$ROOT" sh -c "dpkg -i --force-confold /tmp/gtos_*_amd64.deb" >/dev/null
    grep -q "^GTOS_DDS_PEERS=edited.example.org" "$ROOT/etc/gtos/gtos.env"
    chroot "$ROOT" dpkg -r gtos >/dev/null
    [ ! -e "$ROOT/usr/bin/gtos-worker" ] && [ ! -e "$ROOT/usr/lib/systemd/system/gtos-worker@.service" ]
    grep -q "^GTOS_DDS_PEERS=edited.example.org" "$ROOT/etc/gtos/gtos.env"
    chroot "$ROOT" dpkg -P gtos >/dev/null
    [ ! -e "$ROOT/etc/gtos/gtos.env" ]
    chroot "$ROOT" getent passwd gtos >/dev/null
  ' >"$WORK/host-dpkg.log" 2>&1 || { cat "$WORK/host-dpkg.log"; fail "reinstall, remove or purge of the package"; }
  say "an edited /etc/gtos/gtos.env survives reinstall and remove, purge takes it, the gtos user stays"
  no_mounts "$root"
  rm -rf "$root"  # 1 GB; the logs stay in WORK/host-logs
}

# Inside in_root_ns (called by case_host): the tiny pipeline on three hosts from the root.
case_host_cluster() {
  local root=$WORK/host ns=$SRC/deploy/netns/netns.sh logs=$WORK/host-logs msg uid gid coord p
  export GTOS_NETNS_PREFIX=gd$((RANDOM % 100000)) GTOS_NETNS_HOSTS=3
  msg=$(bash "$ns" check 2>&1) || skip "${msg:-netns.sh check failed}"
  trap 'stop_all; bash "$SRC/deploy/netns/netns.sh" down' EXIT
  bash "$ns" up || fail "netns.sh up (3 hosts)"
  rm -rf "$logs" "$root/var/lib/gtos/runs" && mkdir -p "$logs"
  uid=$(chroot "$root" id -u gtos) gid=$(chroot "$root" id -g gtos)
  # unit HOST INSTANCE UNIT: the installed UNIT's ExecStart with its Environment= lines, then
  # /etc/gtos/gtos.env (EnvironmentFile=), then what this host's admin writes there: the
  # interface and the peers, and the run's config. State/CacheDirectory= made as systemd does.
  unit() {
    local host=$1 inst=$2 u=$3 f cmd line d envs=()
    f=$root/usr/lib/systemd/system/$u
    cmd=$(sed -n 's/^ExecStart=//p' "$f")
    cmd=${cmd//%H/$host} cmd=${cmd//%i/$inst}
    while IFS= read -r line; do envs+=("${line//%i/$inst}"); done < <(sed -n 's/^Environment=//p' "$f")
    while IFS= read -r line; do envs+=("$line"); done < <(grep -E '^[A-Z_]+=' "$root/etc/gtos/gtos.env")
    for d in $(sed -n 's/^StateDirectory=//p' "$f"); do install -d -o "$uid" -g "$gid" -m 0750 "$root/var/lib/${d//%i/$inst}"; done
    for d in $(sed -n 's/^CacheDirectory=//p' "$f"); do install -d -o "$uid" -g "$gid" "$root/var/cache/${d//%i/$inst}"; done
    envs+=(GTOS_RUN_CONFIG=/usr/share/gtos/presets/tiny.yaml)
    say "$host: $cmd"
    bash "$ns" exec "$host" env ROOT="$root" CMD="$cmd" U="$uid:$gid" G="$gid" bash -c '
      exec chroot --userspec="$U" --groups="$G" "$ROOT" /usr/bin/env -i PATH=/usr/bin:/bin HOME=/var/lib/gtos "$@" \
        GTOS_DDS_INTERFACE="$GTOS_NETNS_IF" GTOS_DDS_PEERS="$GTOS_NETNS_PEER" /bin/bash -c "exec $CMD"' bash "${envs[@]}" \
      >"$logs/$host-${u/@/-$inst}.log" 2>&1 &
    pids+=($!)
  }
  unit h1 "" gtos-trainer.service
  unit h2 0 gtos-worker@.service
  unit h3 0 gtos-worker@.service
  unit h1 "" gtos-coordinator.service
  coord=${pids[-1]}
  sleep 2
  for p in "${pids[@]}"; do
    [[ $(readlink "/proc/$p/root") == "$root" ]] || fail "process $p ($(cat "/proc/$p/comm" 2>/dev/null)) does not run in the root"
  done
  local t0=$SECONDS
  timeout 300 tail --pid="$coord" -f /dev/null
  wait "$coord" || { for f in "$logs"/*.log; do echo "--- $f"; tail -n 8 "$f"; done; fail "the coordinator failed"; }
  say "the coordinator finished in $((SECONDS - t0)) s"
  local run=$root/var/lib/gtos/runs/main n2 n3
  golden "$run" || fail "the fresh host's outputs differ from the golden hashes"
  n2=$(sqlite3 "$run/jobs.sqlite" "select count(*) from results where worker = 'h2-0'")
  n3=$(sqlite3 "$run/jobs.sqlite" "select count(*) from results where worker = 'h3-0'")
  say "results stored from h2's worker: $n2, from h3's: $n3"
  [[ $n2 -gt 0 && $n3 -gt 0 ]] || fail "a worker host did no work (h2 $n2, h3 $n3)"
  [[ $(stat -c %u "$run/jobs.sqlite") == "$uid" ]] || fail "the run was not written by the gtos user"
  if grep -rqF "$SRC" "$logs"; then fail "a program's log names the checkout"; fi
  say "PASS: fresh host: apt-get install ./gtos_*.deb, the units' commands on 3 hosts, golden hashes"
  trap - EXIT
  stop_all
  bash "$ns" down
}

case_container() {
  need_root
  need podman podman
  local deb pc=$WORK/podman-conf store=$WORK/podman
  tag=localhost/gtos:deploy-test base=localhost/gtos-base:bookworm net=gtos-ct$$  # (globals: the EXIT trap uses them)
  deb=$(deb_file)
  [[ -n $deb ]] || fail "no package in $BUILD (the package test makes it)"
  [[ -x $WORK/base/usr/bin/apt-get ]] || fail "no Debian root in $WORK/base (the root test makes it)"
  # Podman with its own storage and settings: nothing of the machine's podman is touched.
  mkdir -p "$pc" "$store"
  printf '[storage]\ndriver = "overlay"\ngraphroot = "%s/root"\nrunroot = "%s/run"\n' "$store" "$store" >"$pc/storage.conf"
  export CONTAINERS_STORAGE_CONF=$pc/storage.conf CONTAINERS_CONF=$pc/containers.conf
  cleanup_pods() {
    podman rm -f -t 2 "$net-trainer" "$net-coordinator" "$net-w1" "$net-w2" >/dev/null 2>&1
    podman network rm -f "$net" >/dev/null 2>&1
    podman rmi -f "$tag" "$base" >/dev/null 2>&1
  }
  trap cleanup_pods EXIT
  # What this machine allows, found by trying (a sandbox without CAP_SYS_RESOURCE cannot raise
  # rlimits to podman's defaults; crun refuses a hybrid cgroup v1 + v2 layout, runc does not).
  conf() {
    printf '[containers]\ndefault_ulimits = ["nofile=4096:4096", "nproc=4096:4096"]\n[engine]\nruntime = "%s"\ncgroup_manager = "cgroupfs"\nevents_logger = "file"\n' \
      "$1" >"$pc/containers.conf"
  }
  conf crun
  tar -C "$WORK/base" -c . | podman import - "$base" >"$WORK/podman-import.log" 2>&1 ||
    skip "podman import of the debootstrap root failed: $(tail -n 1 "$WORK/podman-import.log")"
  local rt why="" ok="" out
  for rt in crun runc; do
    command -v "$rt" >/dev/null || { why+=" $rt: not installed;"; continue; }
    conf "$rt"
    if out=$(podman run --rm --network none "$base" true 2>&1); then ok=$rt; break; fi
    why+=" $rt: $(tail -n 1 <<<"$out");"
  done
  [[ -n $ok ]] || skip "podman cannot run a container here:$why"
  say "podman $(podman --version | cut -d' ' -f3) runs containers here with $ok${why:+ (not:$why)}"
  local t0=$SECONDS
  mkdir -p "$WORK/archives/partial"
  bash "$SRC/deploy/container/build.sh" --deb "$deb" --base "$base" --tag "$tag" -- \
    -v "$WORK/archives:/var/cache/apt/archives" >"$WORK/image.log" 2>&1 || { tail -n 15 "$WORK/image.log"; fail "build.sh"; }
  say "image $tag built in $((SECONDS - t0)) s"
  [[ $(podman image inspect "$tag" --format '{{json .Config.Cmd}}') == '["gtos-worker","--threads","1"]' ]] ||
    fail "the image's default command is not gtos-worker"
  local runs=$WORK/container-runs c
  podman network create "$net" >/dev/null || fail "podman network create"
  rm -rf "$runs" && mkdir -p "$runs" && chown 10001:10001 "$runs"
  # As deploy/k8s/gtos.yaml runs them: uid 10001 (the image's USER), read-only root, no
  # capabilities, a scratch /var/cache/gtos, the run directory on a volume, peers by name.
  local k8s=(--network "$net" --read-only --cap-drop ALL --security-opt no-new-privileges
             --mount type=tmpfs,destination=/var/cache/gtos,chown=true
             -e GTOS_DDS_PEERS="$net-coordinator,$net-trainer")
  podman run -d --name "$net-trainer" "${k8s[@]}" "$tag" gtos-trainer --watch >/dev/null || fail "trainer container"
  podman run -d --name "$net-coordinator" "${k8s[@]}" -v "$runs:/var/lib/gtos/runs" "$tag" \
    gtos-coordinator run --config /usr/share/gtos/presets/tiny.yaml --run-dir /var/lib/gtos/runs/main --executor dds \
    >/dev/null || fail "coordinator container"
  podman run -d --name "$net-w1" "${k8s[@]}" "$tag" >/dev/null || fail "worker container 1"
  podman run -d --name "$net-w2" "${k8s[@]}" "$tag" >/dev/null || fail "worker container 2"
  t0=$SECONDS
  local rc
  rc=$(timeout 300 podman wait "$net-coordinator")
  for c in trainer coordinator w1 w2; do podman logs "$net-$c" >"$WORK/container-$c.log" 2>&1; done
  [[ $rc == 0 ]] || { tail -n 8 "$WORK"/container-*.log; fail "the coordinator container exited with '$rc'"; }
  say "the coordinator container finished in $((SECONDS - t0)) s"
  golden "$runs/main" || fail "the containers' outputs differ from the golden hashes"
  local workers
  workers=$(sqlite3 "$runs/main/jobs.sqlite" "select count(distinct worker) from results where job_id like '%/enumerate/0'")
  [[ $workers -ge 2 ]] || fail "enumeration ran on $workers worker(s), expected both worker containers (and maybe the trainer)"
  say "PASS: image from the package; coordinator, trainer and 2 workers as containers; golden hashes"
}

case_race_client() {
  local readme=$SRC/README.md l1 l2 d=$WORK/race-client rc
  l1=$(grep -E '^    build/bin/gtos run .*--serve' "$readme" | head -n 1)
  l2=$(grep -E '^    build/bin/gtos race --pull racer ' "$readme" | head -n 1)
  [[ -n $l1 && -n $l2 ]] || fail "README.md has no race-client lines (gtos run ... --serve, then gtos race --pull racer ...)"
  rm -rf "$d" && mkdir -p "$d/home" && ln -s "$BUILD" "$d/build" && ln -s "$SRC/deploy" "$d/deploy"
  cd "$d" || fail "cd $d"
  say "shell 1:$l1"
  say "shell 2:$l2"
  # Sessions of a user who set nothing: no CYCLONEDDS_URI, no GTOS_DDS_DOMAIN.
  user() { env -u CYCLONEDDS_URI -u GTOS_DDS_DOMAIN HOME="$d/home" "$@"; }
  # (env and setsid exec in place: $! is the session of shell 1, as a terminal's would be.)
  env -u CYCLONEDDS_URI -u GTOS_DDS_DOMAIN HOME="$d/home" setsid bash -c "$l1" >shell1.log 2>&1 &
  shell1=$!
  pids+=($shell1)
  trap 'kill -INT -- -$shell1 2>/dev/null; sleep 2; stop_all' EXIT
  for _ in $(seq 1 600); do
    grep -q "pipeline done" shell1.log && break
    kill -0 "$shell1" 2>/dev/null || { tail -n 5 shell1.log; fail "shell 1 ended before serving"; }
    sleep 0.5
  done
  grep -q "pipeline done" shell1.log || fail "shell 1 did not finish its pipeline in 300 s"
  user timeout 300 setsid bash -c "$l2" >shell2.out 2>shell2.log
  rc=$?
  [[ $rc == 0 ]] || { tail -n 5 shell2.log; fail "shell 2 exited with $rc"; }
  grep -q '"track":"Monza"' shell2.out || fail "the race client printed no race on Monza"
  [[ -s monza.avi ]] || fail "the race client wrote no video"
  say "shell 2 raced the pulled racer on Monza: $(wc -c <monza.avi) bytes of video"
  # The other commands that join the bus, started the same way, are on the same bus: a lone
  # worker, a coordinator it serves, monitor (sees both and the serving trainer), pull-model.
  env -u CYCLONEDDS_URI -u GTOS_DDS_DOMAIN HOME="$d/home" timeout 120 build/bin/gtos-worker --threads 1 --id lone-worker \
    >worker.log 2>&1 &
  local lone=$!
  pids+=($lone)
  user timeout 120 build/bin/gtos-coordinator run --config deploy/presets/tiny.yaml --run-dir runs/lone --stages synthesize \
    --executor dds >coordinator.log 2>&1 || { tail -n 3 coordinator.log; fail "gtos-coordinator (nothing set) got no work done"; }
  [[ $(sqlite3 runs/lone/jobs.sqlite "select count(*) from results where worker = 'lone-worker'") -gt 0 ]] ||
    fail "the lone worker did not serve the lone coordinator"
  user timeout 30 build/bin/gtos monitor --once --json --wait 3 >monitor.json 2>monitor.log || fail "gtos monitor failed"
  grep -q '"worker_id":"lone-worker"' monitor.json || fail "gtos monitor does not see the lone worker: $(cat monitor.json)"
  grep -q '"role":"trainer"' monitor.json || fail "gtos monitor does not see shell 1's trainer"
  user timeout 60 build/bin/gtos pull-model --name regret_mlp --out pulled.gtosnn >pull.log 2>&1 || fail "gtos pull-model failed: $(cat pull.log)"
  cmp -s pulled.gtosnn runs/tiny/model/regret_mlp.gtosnn || fail "the pulled model is not shell 1's"
  # Those on another domain hear nobody and say where they listened: a coordinator (after 10 s
  # without a worker), monitor, pull-model.
  local where="config CYCLONEDDS_URI=file://$SRC/deploy/dds/loopback.xml (the default), domain 201, partition"
  user env GTOS_DDS_DOMAIN=201 timeout 30 build/bin/gtos monitor --once --wait 1 >/dev/null 2>monitor-alone.log ||
    fail "gtos monitor on domain 201 failed"
  grep -q "no job and no worker seen yet; listening on $where gtos.run.\* and gtos.workers" monitor-alone.log ||
    fail "monitor that heard nobody does not say where it listened: $(cat monitor-alone.log)"
  env -u CYCLONEDDS_URI GTOS_DDS_DOMAIN=201 HOME="$d/home" timeout 14 build/bin/gtos-coordinator run \
    --config deploy/presets/tiny.yaml --run-dir runs/alone --executor dds >alone.log 2>&1 &
  local alone=$!
  pids+=($alone)
  user env GTOS_DDS_DOMAIN=201 timeout 60 build/bin/gtos pull-model --name regret_mlp --out none.gtosnn --timeout 2 \
    >none.log 2>&1 && fail "pull-model on domain 201 found a model"
  grep -q "listened on $where gtos.run.\*" none.log || fail "pull-model that heard nobody does not say where it listened: $(cat none.log)"
  [[ $(grep -c . none.log) == 1 ]] || fail "the refusal is not one line: $(cat none.log)"
  say "nobody on domain 201: $(cat none.log)"
  wait "$alone"
  grep -q "waiting for a worker .*listening on $where gtos.run.[0-9a-f]*)" alone.log ||
    fail "a coordinator without workers does not say where it listened: $(tail -n 2 alone.log)"
  say "nobody on domain 201: $(grep -o 'gtos-coordinator: .*waiting for a worker.*' alone.log | head -n 1)"
  kill -TERM "$lone" && wait "$lone"
  [[ $(ps -o sid= -p "$shell1" | tr -d ' ') == "$shell1" ]] || fail "shell 1 is not a session of its own"
  kill -INT -- "-$shell1" || fail "cannot send Ctrl-C to shell 1"
  wait "$shell1"
  rc=$?
  trap stop_all EXIT
  [[ $rc == 0 ]] || fail "shell 1 (gtos run --serve) ended with $rc after Ctrl-C"
  say "PASS: the README's two commands, a lone worker and coordinator, monitor and pull-model meet on the default bus"
}

case ${case_} in
  install | package | root | host | host-cluster | container | race-client) "case_${case_//-/_}" ;;
  *) echo "usage: deploy_test.sh install|package|root|host|container|race-client SRC_DIR BUILD_DIR WORK_DIR"; exit 2 ;;
esac
