#!/usr/bin/env bash
# Two "hosts" in network namespaces (deploy/netns/netns.sh, Cyclone config deploy/netns/netns.xml):
# a writer in h1 reaches a reader in h2 over the veth pair with unicast discovery; after `cut`
# nothing arrives; after `restore` data flows again. Prints the timings.
# usage: netns_test.sh PROBE DEPLOY_DIR        exit 0 pass, 1 fail, 77 skip (no namespaces here)
set -uo pipefail
PROBE=$1 DEPLOY=$2
say() { echo "netns_test: $*"; }
NETNS="$DEPLOY/netns/netns.sh"
# Names of our own (interface names are at most 15 characters), so runs do not collide.
export GTOS_NETNS_PREFIX=gt$((RANDOM % 100000))
msg=$(bash "$NETNS" check 2>&1)
rc=$?
if ((rc != 0)); then say "SKIP: ${msg:-netns.sh check failed}"; exit 77; fi

WORK=$(mktemp -d /tmp/gtos-netns.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
  bash "$NETNS" down
  rm -rf "$WORK"
}
trap cleanup EXIT
bash "$NETNS" up || { say "FAIL netns.sh up"; exit 1; }
bash "$NETNS" up || { say "FAIL netns.sh up is not idempotent"; exit 1; }
now() { date +%s.%N; }

CUT_AT=5 RESTORE_AT=9 WRITE_S=17
bash "$NETNS" exec h2 timeout -k 2 30 "$PROBE" sub --duration $((WRITE_S + 2)) --log-samples \
  >"$WORK/sub.out" 2>"$WORK/sub.err" &
pids+=($!)
sleep 0.5
t_start=$(now)
bash "$NETNS" exec h1 timeout -k 2 30 "$PROBE" pub --origin h1 --duration $WRITE_S \
  >"$WORK/pub.out" 2>"$WORK/pub.err" &
pids+=($!)
sleep $CUT_AT
t_cut=$(now)
bash "$NETNS" cut
sleep $((RESTORE_AT - CUT_AT))
t_restore=$(now)
bash "$NETNS" restore
wait "${pids[@]}"
pids=()
say "writer: $(tail -n1 "$WORK/pub.out")"
say "reader: $(tail -n1 "$WORK/sub.out")"

# Sample receive times against the cut and restore times (same clock: one machine).
read -r before during after first last_before first_after < <(awk -v s="$t_start" -v c="$t_cut" \
  -v r="$t_restore" '
  /^sample/ { sub("t=", "", $2); t = $2 + 0
    if (t < c) { b++; lb = t; if (!f) f = t }
    else if (t > c + 0.5 && t < r) d++
    else if (t >= r) { a++; if (!fa) fa = t } }
  END { printf "%d %d %d %.3f %.3f %.3f\n", b, d, a, (f ? f - s : -1), (lb ? c - lb : -1),
        (fa ? fa - r : -1) }' "$WORK/sub.out")
say "samples: ${before} before the cut (first ${first} s after the writer started," \
  "last ${last_before} s before the cut), ${during} during it, ${after} after the restore" \
  "(first ${first_after} s after it)"
failures=0
check() { if eval "$2"; then say "ok   $1"; else say "FAIL $1"; failures=$((failures + 1)); fi; }
check "data crosses from h1 to h2 (>= 20 samples before the cut)" "[[ $before -ge 20 ]]"
check "nothing arrives while the link is cut" "[[ $during -eq 0 ]]"
check "data flows again after the restore (>= 5 samples)" "[[ $after -ge 5 ]]"
((failures)) && { tail -n3 "$WORK"/*.err; exit 1; }
say "PASS"
