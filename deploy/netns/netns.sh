#!/usr/bin/env bash
# Two "hosts" on one machine for multi-host tests: network namespaces gtos-h1 and gtos-h2 joined
# by a veth pair (gtos-veth1 10.77.0.1/24 in h1, gtos-veth2 10.77.0.2/24 in h2). Needs root (or
# CAP_NET_ADMIN + CAP_SYS_ADMIN) and iproute2.
#
#   netns.sh up                 create both namespaces and the link (idempotent)
#   netns.sh down               remove them (idempotent)
#   netns.sh exec h1|h2 CMD...  run CMD in a namespace with GTOS_NETNS_IF, GTOS_NETNS_PEER and,
#                               unless already set, CYCLONEDDS_URI=file://.../netns/netns.xml
#   netns.sh cut | restore      take the link down / up (both ends), as a cable pull
#   netns.sh status             show the namespaces, addresses and link state
#   netns.sh check              exit 0 if namespaces can be made here, 77 (with a message) if not
# GTOS_NETNS_PREFIX (default "gtos") renames everything, so that tests can run side by side.
# GTOS_NETNS_HOSTS=N (3..9; default 2) makes N hosts h1..hN (10.77.0.1..N) on one switch (a
# bridge in namespace <prefix>-sw) instead of the h1--h2 pair; exec, cut and restore take any hK.
set -euo pipefail
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
PFX=${GTOS_NETNS_PREFIX:-gtos}
NS1=$PFX-h1 NS2=$PFX-h2 IF1=$PFX-veth1 IF2=$PFX-veth2
ADDR1=10.77.0.1 ADDR2=10.77.0.2
[[ ${#IF1} -le 15 ]] || { echo "netns.sh: GTOS_NETNS_PREFIX too long for an interface name" >&2; exit 2; }
HOSTS=${GTOS_NETNS_HOSTS:-2}
[[ $HOSTS =~ ^[2-9]$ ]] || { echo "netns.sh: GTOS_NETNS_HOSTS='$HOSTS': give 2 to 9 hosts" >&2; exit 2; }
SW=$PFX-sw BR=$PFX-br

die() { echo "netns.sh: error: $*" >&2; exit 1; }
have_ns() { ip netns list 2>/dev/null | awk '{print $1}' | grep -qx "$1"; }
in_ns() { local ns=$1; shift; ip netns exec "$ns" "$@"; }

check() {
  command -v ip >/dev/null || { echo "netns.sh: iproute2 (ip) is not installed"; return 77; }
  local probe=$PFX-probe$$
  if ! ip netns add "$probe" 2>/dev/null; then
    echo "netns.sh: 'ip netns add' is not permitted here (needs root / CAP_SYS_ADMIN)"
    return 77
  fi
  local ok=0
  ip link add "gtp$$a" type veth peer name "gtp$$b" 2>/dev/null && ip link del "gtp$$a" || ok=77
  ip netns del "$probe"
  ((ok == 0)) || echo "netns.sh: veth pairs cannot be made here"
  return $ok
}

# N hosts on a switch: hK's $PFX-vethK (10.77.0.K) -- $PFX-swK, a port of bridge $BR in $SW.
up_switch() {
  local k ns
  have_ns "$SW" || ip netns add "$SW"
  in_ns "$SW" ip link show "$BR" >/dev/null 2>&1 || in_ns "$SW" ip link add "$BR" type bridge
  in_ns "$SW" ip link set "$BR" up
  for k in $(seq 1 "$HOSTS"); do
    ns=$PFX-h$k
    have_ns "$ns" || ip netns add "$ns"
    if ! in_ns "$ns" ip link show "$PFX-veth$k" >/dev/null 2>&1; then
      ip link del "$PFX-veth$k" 2>/dev/null || true
      ip link add "$PFX-veth$k" type veth peer name "$PFX-sw$k"
      ip link set "$PFX-veth$k" netns "$ns"
      ip link set "$PFX-sw$k" netns "$SW"
      in_ns "$SW" ip link set "$PFX-sw$k" master "$BR"
    fi
    in_ns "$ns" ip addr replace "10.77.0.$k/24" dev "$PFX-veth$k"
    in_ns "$SW" ip link set "$PFX-sw$k" up
    in_ns "$ns" ip link set "$PFX-veth$k" up
    in_ns "$ns" ip link set lo up
  done
}

up() {
  if ((HOSTS > 2)); then up_switch; return; fi
  have_ns "$NS1" || ip netns add "$NS1"
  have_ns "$NS2" || ip netns add "$NS2"
  if ! in_ns "$NS1" ip link show "$IF1" >/dev/null 2>&1; then
    ip link del "$IF1" 2>/dev/null || true  # a half-made pair left in the root namespace
    ip link add "$IF1" type veth peer name "$IF2"
    ip link set "$IF1" netns "$NS1"
    ip link set "$IF2" netns "$NS2"
  fi
  in_ns "$NS1" ip addr replace "$ADDR1/24" dev "$IF1"
  in_ns "$NS2" ip addr replace "$ADDR2/24" dev "$IF2"
  restore
  in_ns "$NS1" ip link set lo up
  in_ns "$NS2" ip link set lo up
}

down() {
  local k
  for k in 1 2 3 4 5 6 7 8 9; do  # deleting a namespace deletes its veth end and the pair
    if have_ns "$PFX-h$k"; then ip netns del "$PFX-h$k"; fi
  done
  if have_ns "$SW"; then ip netns del "$SW"; fi
  return 0
}

cut() {
  local k
  for k in $(seq 1 "$HOSTS"); do in_ns "$PFX-h$k" ip link set "$PFX-veth$k" down; done
}

restore() {
  local k
  for k in $(seq 1 "$HOSTS"); do in_ns "$PFX-h$k" ip link set "$PFX-veth$k" up; done
}

run_in() {
  [[ $# -ge 2 ]] || die "usage: netns.sh exec h1|h2 CMD..."
  local host=$1 ns ifname peer; shift
  local k=${host#"$PFX-"} j
  k=${k#h}
  [[ $k =~ ^[1-9]$ && $k -le $HOSTS ]] || die "unknown host '$host' (h1 ... h$HOSTS)"
  # Peers: the other hosts and this one (processes on one "host" discover each other too).
  ns=$PFX-h$k ifname=$PFX-veth$k peer=""
  for j in $(seq 1 "$HOSTS"); do [[ $j == "$k" ]] || peer+="10.77.0.$j,"; done
  peer+="10.77.0.$k"
  have_ns "$ns" || die "namespace $ns does not exist (netns.sh up)"
  exec ip netns exec "$ns" env GTOS_NETNS_IF="$ifname" GTOS_NETNS_PEER="$peer" \
    CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$HERE/netns.xml}" "$@"
}

status() {
  local ns
  for ns in $(for k in $(seq 1 "$HOSTS"); do echo "$PFX-h$k"; done); do
    if have_ns "$ns"; then echo "== $ns"; in_ns "$ns" ip -br addr; else echo "== $ns: absent"; fi
  done
}

case "${1:-}" in
  up) up ;;
  down) down ;;
  cut) cut ;;
  restore) restore ;;
  exec) shift; run_in "$@" ;;
  status) status ;;
  check) check ;;
  -h|--help|help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//' ;;
  *) echo "usage: netns.sh up|down|exec|cut|restore|status|check (--help)" >&2; exit 2 ;;
esac
