#!/usr/bin/env bash
# Runs a command in a network namespace of its own whose loopback loses a
# share of the IPv4 UDP packets, IP fragments included (issue 14 §2):
#   - lo at MTU 1500, as Ethernet: a datagram of more than 1472 bytes travels
#     as several IP fragments, and losing one loses the datagram;
#   - multicast routed over lo (LCM's udpm);
#   - an nftables rule at lo's ingress (netdev family: every packet as it
#     arrives, each fragment on its own, before reassembly) dropping each
#     IPv4 UDP packet with probability PCT / 100 (nft's numgen random: not
#     seeded, so the loss pattern differs from run to run).
# Every process of the command shares the one loopback: a lost fragment is
# lost for every receiver at once (one host; scripts/lab.sh makes hosts).
#
#   scripts/lossy_netns.sh [--loss PCT] [--counters FILE] -- COMMAND [ARGS...]
#
# PCT: 0 to 100, one decimal at most (default 10). The namespace is removed on
# exit, Ctrl-C included. At the end the rules' counters go to stderr (and to
# FILE): packets seen, non-first fragments among them and how many of those
# were dropped, packets dropped in all. (Non-first fragments have no UDP
# header, but every fragment's IP header names the protocol: the rules match
# them all.)
# Exit code: the command's; 2 for bad flags; 1 if the namespace cannot be made
# (needs root, ip from iproute2, nft from nftables).
set -uo pipefail
LOSS=10
COUNTERS=""
usage() { echo "usage: lossy_netns.sh [--loss PCT] [--counters FILE] -- COMMAND [ARGS...]" >&2; }
while (($#)); do
  case "$1" in
    --loss) [[ $# -ge 2 ]] || { echo "lossy_netns.sh: --loss needs a value" >&2; exit 2; }; LOSS=$2; shift 2 ;;
    --counters) [[ $# -ge 2 ]] || { echo "lossy_netns.sh: --counters needs a file" >&2; exit 2; }; COUNTERS=$2; shift 2 ;;
    --) shift; break ;;
    -h | --help) usage; exit 0 ;;
    *) echo "lossy_netns.sh: unknown option '$1'" >&2; usage; exit 2 ;;
  esac
done
(($#)) || { echo "lossy_netns.sh: no command given" >&2; usage; exit 2; }
if ! [[ $LOSS =~ ^[0-9]+(\.[0-9])?$ ]] || ! awk -v l="$LOSS" 'BEGIN { exit !(l >= 0 && l <= 100) }'; then
  echo "lossy_netns.sh: --loss '$LOSS': a percentage from 0 to 100 with at most one decimal" >&2
  exit 2
fi
PER_MILLE=$(awk -v l="$LOSS" 'BEGIN { printf "%d", l * 10 + 0.5 }')
[[ $(id -u) -eq 0 ]] || { echo "lossy_netns.sh: needs root (network namespaces, nftables)" >&2; exit 1; }
command -v nft >/dev/null || { echo "lossy_netns.sh: no nft (Debian package nftables; scripts/setup.sh installs it)" >&2; exit 1; }
command -v ip >/dev/null || { echo "lossy_netns.sh: no ip (Debian package iproute2)" >&2; exit 1; }

NS="grtc-loss-$$-$RANDOM"
cleanup() {
  # Only our own namespace; processes still in it are ended by its removal's
  # caller (the command's own trap), so give them a moment.
  if ip netns list 2>/dev/null | grep -qw "$NS"; then
    for pid in $(ip netns pids "$NS" 2>/dev/null); do kill -TERM "$pid" 2>/dev/null; done
    sleep 0.2
    for pid in $(ip netns pids "$NS" 2>/dev/null); do kill -KILL "$pid" 2>/dev/null; done
    ip netns del "$NS" 2>/dev/null
  fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM
ip netns add "$NS" || { echo "lossy_netns.sh: cannot add network namespace $NS" >&2; exit 1; }
in_ns() { ip netns exec "$NS" "$@"; }
in_ns ip link set lo up && in_ns ip link set lo multicast on && in_ns ip link set lo mtu 1500 &&
  in_ns ip route add 224.0.0.0/4 dev lo || { echo "lossy_netns.sh: cannot set up lo in $NS" >&2; exit 1; }
in_ns nft -f - <<NFT || { echo "lossy_netns.sh: nft refused the loss rule" >&2; exit 1; }
table netdev grtc_loss {
  chain ingress {
    type filter hook ingress device lo priority 0;
    meta protocol ip ip protocol udp counter comment "seen"
    meta protocol ip ip protocol udp ip frag-off & 0x1fff != 0 numgen random mod 1000 < $PER_MILLE counter drop comment "fragments-dropped"
    meta protocol ip ip protocol udp ip frag-off & 0x1fff != 0 counter accept comment "fragments-kept"
    meta protocol ip ip protocol udp numgen random mod 1000 < $PER_MILLE counter drop comment "others-dropped"
  }
}
NFT
in_ns "$@"
status=$?
counts=$(in_ns nft list table netdev grtc_loss 2>/dev/null | sed -nE 's/.*counter packets ([0-9]+) .*comment "([^"]+)".*/\2 \1/p')
get() { awk -v k="$1" '$1 == k { print $2 }' <<<"$counts"; }
seen=$(get seen) fdrop=$(get fragments-dropped) fkept=$(get fragments-kept) odrop=$(get others-dropped)
line=$(awk -v s="${seen:-0}" -v fd="${fdrop:-0}" -v fk="${fkept:-0}" -v od="${odrop:-0}" -v l="$LOSS" \
  'BEGIN { f = fd + fk; d = fd + od
    printf "lossy_netns: %s %% loss asked: %d UDP packets at lo (%d of them non-first fragments, %d of those dropped), %d dropped (%.1f %%)",
      l, s, f, fd, d, s ? 100 * d / s : 0 }')
echo "$line" >&2
[[ -n $COUNTERS ]] && echo "$line" >"$COUNTERS"
exit "$status"
