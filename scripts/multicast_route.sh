#!/usr/bin/env bash
# Makes sure UDP multicast (LCM's udpm transport) has a route on this host.
# A machine on a network usually has one (its default route). A machine with
# loopback only (containers, CI sandboxes) has none and LCM then fails with
# "requires a valid multicast route": there, as root, send multicast over lo.
# Never touches a host that already routes multicast.
set -euo pipefail
if ip route get 224.0.0.1 >/dev/null 2>&1; then
  exit 0
fi
if [[ $(id -u) -ne 0 ]]; then
  echo "multicast_route.sh: no multicast route; as root run: ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo" >&2
  exit 1
fi
ip link set lo up
ip link set lo multicast on
ip route add 224.0.0.0/4 dev lo
echo "multicast_route.sh: added a multicast route on lo (this host only)" >&2
