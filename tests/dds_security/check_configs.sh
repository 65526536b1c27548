#!/usr/bin/env bash
# Every Cyclone XML config under deploy/ is well-formed and makes a working participant (Cyclone
# refuses unknown elements and bad values at participant creation); loopback.xml carries data
# and admits more than the 10 processes per host of Cyclone's default; the configs that need
# environment variables fail with a message naming the missing one; the systemd units verify and
# the Kubernetes manifest parses and names only what the package installs.
# usage: check_configs.sh PROBE DEPLOY_DIR      exit 0 pass, 1 fail
set -uo pipefail
PROBE=$1 DEPLOY=$2
say() { echo "check_configs: $*"; }
failures=0
check() {
  local what=$1; shift
  if "$@"; then say "ok   $what"; else say "FAIL $what"; failures=$((failures + 1)); fi
}
WORK=$(mktemp -d /tmp/gtos-dds-configs.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
DOMAIN=$((100 + RANDOM % 120))
run() { timeout -k 2 20 "$PROBE" "$@" --domain "$DOMAIN"; }
creates() {  # creates FILE [env args]: the config makes a participant
  local f=$1; shift
  env "$@" CYCLONEDDS_URI="file://$f" timeout -k 2 20 "$PROBE" create --domain "$DOMAIN" \
    >"$WORK/create.out" 2>&1
}
missing() {  # missing FILE VAR [env args]: without VAR, creation fails with a message naming it
  local f=$1 var=$2; shift 2
  ! creates "$f" -u "$var" "$@" && grep -q "$var" "$WORK/create.out"
}

if command -v xmllint >/dev/null; then
  for f in "$DEPLOY"/dds/*.xml "$DEPLOY"/netns/*.xml; do
    check "well-formed: ${f#"$DEPLOY"/}" xmllint --noout "$f"
  done
fi

check "loopback.xml creates a participant" creates "$DEPLOY/dds/loopback.xml"
check "cluster.xml creates a participant (interface lo, peers 127.0.0.1,localhost)" \
  creates "$DEPLOY/dds/cluster.xml" GTOS_DDS_INTERFACE=lo GTOS_DDS_PEERS=127.0.0.1,localhost
check "cluster.xml without GTOS_DDS_INTERFACE fails naming it" \
  missing "$DEPLOY/dds/cluster.xml" GTOS_DDS_INTERFACE GTOS_DDS_PEERS=127.0.0.1
check "cluster.xml without GTOS_DDS_PEERS fails naming it" \
  missing "$DEPLOY/dds/cluster.xml" GTOS_DDS_PEERS GTOS_DDS_INTERFACE=lo
check "secure-loopback.xml without GTOS_DDS_SECURITY_DIR fails naming it" \
  missing "$DEPLOY/dds/secure-loopback.xml" GTOS_DDS_SECURITY_DIR GTOS_DDS_IDENTITY=worker
check "netns/netns.xml creates a participant (interface lo, peer 127.0.0.1)" \
  creates "$DEPLOY/netns/netns.xml" GTOS_NETNS_IF=lo GTOS_NETNS_PEER=127.0.0.1

# Data flows over loopback.xml and over cluster.xml pointed at loopback.
flows() {  # flows URI: a reader gets >= 10 of the ~20 samples a writer sends in 2 s
  CYCLONEDDS_URI=$1 run sub --duration 4 >"$WORK/sub.out" 2>&1 &
  local sub=$!
  sleep 0.5
  CYCLONEDDS_URI=$1 run pub --origin w --duration 2 >/dev/null 2>&1
  wait $sub
  local n
  n=$(sed -n 's/^received total=\([0-9]*\).*/\1/p' "$WORK/sub.out")
  say "     $(tail -n1 "$WORK/sub.out")"
  [[ -n "$n" && "$n" -ge 10 ]]
}
check "loopback.xml carries data" flows "file://$DEPLOY/dds/loopback.xml"
export GTOS_DDS_INTERFACE=lo GTOS_DDS_PEERS=127.0.0.1
check "cluster.xml carries data (interface lo)" flows "file://$DEPLOY/dds/cluster.xml"
unset GTOS_DDS_INTERFACE GTOS_DDS_PEERS

# Cyclone's default MaxAutoParticipantIndex (9) fails the 11th process on a host: 14 at once.
many() {
  local pids=() i bad=0
  for i in $(seq 14); do
    CYCLONEDDS_URI="file://$DEPLOY/dds/loopback.xml" run sub --duration 3 >/dev/null 2>&1 &
    pids+=($!)
  done
  for i in "${pids[@]}"; do wait "$i" || bad=$((bad + 1)); done
  [[ $bad -eq 0 ]] || say "     $bad of 14 participants failed"
  [[ $bad -eq 0 ]]
}
check "loopback.xml admits 14 processes at once" many

# systemd units: `systemd-analyze verify` with stand-in binaries (it wants ExecStart to exist)
# and the shared drop-in; any warning fails.
units() {
  local d=$WORK/units b out
  mkdir -p "$d/bin"
  for b in gtos-worker gtos-coordinator gtos-trainer; do printf '#!/bin/sh\n' >"$d/bin/$b"; chmod +x "$d/bin/$b"; done
  cp -r "$DEPLOY/systemd/gtos-.service.d" "$d/"
  for b in "$DEPLOY"/systemd/*.service; do sed "s|/usr/bin/|$d/bin/|" "$b" >"$d/$(basename "$b")"; done
  cp "$d/gtos-worker@.service" "$d/gtos-worker@0.service"
  out=$(cd "$d" && SYSTEMD_UNIT_PATH="$d:" systemd-analyze verify gtos-worker@0.service \
    gtos-coordinator.service gtos-trainer.service 2>&1)
  [[ -z "$out" ]] || say "     $out"
  [[ -z "$out" ]]
}
if command -v systemd-analyze >/dev/null; then
  check "systemd units verify cleanly" units
else
  say "skip systemd units: no systemd-analyze"
fi

# The Kubernetes manifest parses, has its objects, runs the gtos image, and every absolute path
# in its commands is a program or data file the package installs (/usr/bin/gtos-*, a file of
# /usr/share/gtos = deploy/) or lies under one of the pod's volumes.
manifest() {
  python3 - "$DEPLOY/k8s/gtos.yaml" "$DEPLOY" <<'EOF'
import os, sys, yaml
docs = [d for d in yaml.safe_load_all(open(sys.argv[1])) if d]
deploy = sys.argv[2]
kinds = sorted((d["kind"], d["metadata"]["name"]) for d in docs)
need = {("Deployment", "gtos-worker"), ("Deployment", "gtos-trainer"), ("Job", "gtos-coordinator"),
        ("PersistentVolumeClaim", "gtos-runs"), ("Service", "gtos-coordinator"), ("Service", "gtos-trainer")}
bad = [f"missing {k}/{n}" for k, n in sorted(need - set(kinds))]
for d in docs:
    spec = d.get("spec", {}).get("template", {}).get("spec")
    if not spec:
        continue
    for c in spec["containers"]:
        if not c["image"].startswith("gtos:"):
            bad.append(f"{c['name']}: image {c['image']} is not the gtos image")
        mounts = [m["mountPath"] for m in c.get("volumeMounts", [])]
        for a in c["command"]:
            a = str(a)
            if not a.startswith("/") or any(a == m or a.startswith(m + "/") for m in mounts):
                continue
            if a.startswith("/usr/bin/gtos"):
                ok = a[len("/usr/bin/"):] in ("gtos", "gtos-coordinator", "gtos-worker", "gtos-trainer")
            elif a.startswith("/usr/share/gtos/"):
                ok = os.path.exists(os.path.join(deploy, a[len("/usr/share/gtos/"):]))
            else:
                ok = False
            if not ok:
                bad.append(f"{c['name']}: {a} is not installed by the package nor a volume")
print("     objects:", ", ".join(f"{k}/{n}" for k, n in kinds), "|", "; ".join(bad) or "paths: installed or volumes")
sys.exit(1 if bad else 0)
EOF
}
if python3 -c 'import yaml' 2>/dev/null; then
  check "k8s/gtos.yaml parses, has its objects, names only installed paths and volumes" manifest
else
  say "skip k8s manifest: no python3 yaml module"
fi

((failures)) && { say "$failures check(s) failed"; exit 1; }
say "PASS"
