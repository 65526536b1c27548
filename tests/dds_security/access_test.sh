#!/usr/bin/env bash
# DDS Security end to end with the configs of deploy/dds/ and the material of
# deploy/security/make-security.sh:
#   - a secured "trainer" publishes gtos_model; a secured "client" (subscribe-only) reads it;
#   - (a) a participant without security and (b) an "intruder" with a certificate from another CA
#     can neither read gtos_model nor inject samples that the client accepts; each of them does
#     read its own kind's samples (so a zero is not a broken reader);
#   - access control: the subscribe-only client may not create a writer, nobody may use a
#     non-gtos topic, an identity signed by the right CA but absent from the permissions cannot
#     join, a tampered permissions document is refused; make-security.sh is idempotent.
# usage: access_test.sh PROBE DEPLOY_DIR [PLUGIN_DIR]      exit 0 pass, 1 fail, 77 skip
set -uo pipefail
PROBE=$1 DEPLOY=$2 PLUGINS=${3:-}
SKIP=77
say() { echo "access_test: $*"; }
skip() { say "SKIP: $*"; exit $SKIP; }
failures=0
check() {  # check DESCRIPTION COMMAND...: a failed check is reported, the test goes on
  local what=$1; shift
  if "$@"; then say "ok   $what"; else say "FAIL $what"; failures=$((failures + 1)); fi
}

command -v openssl >/dev/null || skip "openssl not installed"
[[ -x "$PROBE" ]] || { say "probe $PROBE missing"; exit 1; }
export GTOS_DDS_SECURITY_LIBDIR=${PLUGINS:-${GTOS_DDS_SECURITY_LIBDIR:-/usr/lib/x86_64-linux-gnu/libddsc0debian}}
for p in auth ac crypto; do
  [[ -f "$GTOS_DDS_SECURITY_LIBDIR/libdds_security_$p.so" ]] ||
    skip "Cyclone DDS security plugin libdds_security_$p.so not in $GTOS_DDS_SECURITY_LIBDIR"
done

WORK=$(mktemp -d /tmp/gtos-dds-security.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT
SEC=$WORK/sec
MAKE="$DEPLOY/security/make-security.sh"

say "making the material in $SEC"
bash "$MAKE" "$SEC" --participants "trainer client worker" --readonly client >"$WORK/make1.log" 2>&1 ||
  { cat "$WORK/make1.log"; say "FAIL make-security.sh"; exit 1; }
sums() { (cd "$SEC" && find . -type f -print0 | sort -z | xargs -0 sha256sum); }
sums >"$WORK/sums1"
bash "$MAKE" "$SEC" --participants "trainer client worker" --readonly client >"$WORK/make2.log" 2>&1
rc2=$?
sums >"$WORK/sums2"
check "make-security.sh twice: exit 0, every file unchanged" \
  bash -c "[[ $rc2 -eq 0 ]] && cmp -s '$WORK/sums1' '$WORK/sums2'"
check "make-security.sh rejects a bad option" bash -c "! bash '$MAKE' '$SEC' --bogus 2>/dev/null"

# A domain of our own, so parallel tests do not see each other.
DOMAIN=$((100 + RANDOM % 120))
LOOP="file://$DEPLOY/dds/loopback.xml"
SECURE="file://$DEPLOY/dds/secure-loopback.xml"
FRAGMENT="$LOOP,file://$DEPLOY/dds/security.xml"
probe() {  # probe URI SECURITY_DIR IDENTITY ARGS...   (timeout-bounded)
  local uri=$1 dir=$2 id=$3; shift 3
  CYCLONEDDS_URI=$uri GTOS_DDS_SECURITY_DIR=$dir GTOS_DDS_IDENTITY=$id \
    timeout -k 2 30 "$PROBE" "$@" --domain "$DOMAIN"
}
bg() {  # bg NAME probe-args...: run in the background, output in $WORK/NAME.out
  local name=$1; shift
  probe "$@" >"$WORK/$name.out" 2>"$WORK/$name.err" &
  pids+=($!)
}

say "phase 1: readers up, then writers for 6 s (domain $DOMAIN)"
READ_S=14 WRITE_S=6
bg client   "$FRAGMENT" "$SEC" client sub --duration $READ_S
bg plain    "$LOOP" "" "" sub --duration $READ_S
bg intruder "$SECURE" "$SEC/intruder" intruder sub --duration $READ_S
sleep 2
bg w_trainer  "$SECURE" "$SEC" trainer pub --origin trainer --duration $WRITE_S
bg w_plain    "$LOOP" "" "" pub --origin plain --duration $WRITE_S
bg w_intruder "$SECURE" "$SEC/intruder" intruder pub --origin intruder --duration $WRITE_S
wait "${pids[@]}"
pids=()
for f in client plain intruder w_trainer w_plain w_intruder; do
  say "$f: $(tail -n1 "$WORK/$f.out" 2>/dev/null) | stderr: $(tail -n1 "$WORK/$f.err" 2>/dev/null | cut -c1-160)"
done
count() {  # count NAME ORIGIN: samples NAME received from ORIGIN
  sed -n 's/^received .*origins=//p' "$WORK/$1.out" | tr ',' '\n' | sed -n "s/^$2://p" | head -n1 |
    grep . || echo 0
}
ok_min() { local n; n=$(count "$1" "$2"); [[ -n "$n" && "$n" -ge "$3" ]]; }
ok_none() { grep -q '^received ' "$WORK/$1.out" && [[ $(count "$1" "$2") -eq 0 ]]; }
MIN=20  # of the ~60 written in 6 s at 10 Hz; discovery and the handshake take the rest
check "valid client read >= $MIN trainer samples" ok_min client trainer $MIN
check "valid client accepted 0 samples injected without security" ok_none client plain
check "valid client accepted 0 samples injected by the intruder" ok_none client intruder
check "reader without security got 0 trainer samples" ok_none plain trainer
check "reader without security works (read >= $MIN plain samples)" ok_min plain plain $MIN
check "intruder reader got 0 trainer samples" ok_none intruder trainer
check "intruder reader works (read >= $MIN of its own samples)" ok_min intruder intruder $MIN

say "phase 2: access control"
rc_of() { "$@" >/dev/null 2>&1; echo $?; }
check "subscribe-only client may not create a gtos_model writer (exit 3)" \
  test "$(rc_of probe "$SECURE" "$SEC" client pub --duration 0.1)" -eq 3
check "trainer may not use a non-gtos topic (exit 3)" \
  test "$(rc_of probe "$SECURE" "$SEC" trainer sub --topic other_model --duration 0.1)" -eq 3
# An identity signed by the right CA, but with no grant in permissions.p7s.
STRANGER=$WORK/stranger
cp -r "$SEC" "$STRANGER"
mkdir -p "$STRANGER/identities/stranger"
openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$STRANGER/identities/stranger/key.pem" 2>/dev/null
openssl req -new -key "$STRANGER/identities/stranger/key.pem" -subj "/O=GTOS/CN=stranger" |
  openssl x509 -req -CA "$SEC/identity_ca.pem" -CAkey "$SEC/ca/identity_ca.key" -set_serial 7 \
    -days 30 -out "$STRANGER/identities/stranger/cert.pem" 2>/dev/null
check "identity from the right CA without a grant cannot join (exit 2)" \
  test "$(rc_of probe "$SECURE" "$STRANGER" stranger create)" -eq 2
# The signed permissions edited after signing: grant the stranger by renaming a subject.
TAMPER=$WORK/tamper
cp -r "$STRANGER" "$TAMPER"
sed -i 's/CN=worker,O=GTOS/CN=stranger,O=GTOS/' "$TAMPER/permissions.p7s"
check "tampered permissions.p7s is refused (exit 2)" \
  bash -c "! cmp -s '$STRANGER/permissions.p7s' '$TAMPER/permissions.p7s' &&
           [[ $(rc_of probe "$SECURE" "$TAMPER" stranger create) -eq 2 ]]"
# Control: once make-security.sh has granted it (it grants every folder in identities/), it joins.
bash "$MAKE" "$STRANGER" --no-intruder >"$WORK/make3.log" 2>&1
check "the same identity joins once granted by make-security.sh (exit 0)" \
  test "$(rc_of probe "$SECURE" "$STRANGER" stranger create)" -eq 0
check "valid identity joins with the untampered documents (exit 0)" \
  test "$(rc_of probe "$SECURE" "$SEC" worker create)" -eq 0

if ((failures)); then
  say "$failures check(s) failed; logs:"
  for f in "$WORK"/*.err; do [[ -s "$f" ]] && { echo "== $f"; tail -n5 "$f"; }; done
  exit 1
fi
say "PASS"
