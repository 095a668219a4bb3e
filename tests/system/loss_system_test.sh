#!/usr/bin/env bash
# A session of the LCM system with 10 % random loss of UDP packets, IP
# fragments included (issue 14 §2): grtc-sim, two grtc-workers and
# grtc-coordinator (scripted guidance on scenes/bench/scene_02.xml) in a
# network namespace of their own (scripts/lossy_netns.sh: lo at MTU 1500,
# nftables dropping 10 % of the packets at lo's ingress). The session
# succeeds, nftables dropped packets and fragments were among them, and the
# coordinator reports what it sent again.
#   loss_system_test.sh BUILD_DIR SOURCE_DIR PORT
# Exit 77 (skipped) without root or nft.
set -uo pipefail
if [[ ${1:-} == --inner ]]; then
  BUILD=$2 SRC=$3 PORT=$4 WORK=$5
  export LCM_DEFAULT_URL="udpm://239.255.76.91:$PORT?ttl=0"
  PIDS=()
  trap 'for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null; done; wait' EXIT
  "$BUILD"/simulator/grtc-sim --scene "$SRC/scenes/bench/scene_02.xml" 2>"$WORK/sim.log" &
  PIDS+=($!)
  for i in 1 2; do
    "$BUILD"/planner/grtc-worker --id "worker-$i" 2>"$WORK/worker-$i.log" &
    PIDS+=($!)
  done
  timeout 45 "$BUILD"/planner/grtc-coordinator --source "scripted:$SRC/scenes/guidance/scene_02.jsonl" \
    --min-workers 2 --time-limit 30 --push-time-limit 10 --wait 20 --log-dir "$WORK" --session-id test-loss --json \
    >"$WORK/result.json" 2>"$WORK/coordinator.log"
  echo $? >"$WORK/exit_code"
  exit 0
fi
BUILD=$1 SRC=$2 PORT=$3
[[ $(id -u) -eq 0 ]] || { echo "SKIP: needs root for a network namespace"; exit 77; }
command -v nft >/dev/null || { echo "SKIP: no nft (Debian package nftables)"; exit 77; }
WORK=$(mktemp -d "${TMPDIR:-/tmp}/grtc-system-loss-XXXXXX")
fail() {
  echo "FAIL (loss): $*" >&2
  for f in "$WORK"/*.log "$WORK"/*.txt; do echo "--- $f" >&2; tail -n 30 "$f" >&2; done
  exit 1
}
timeout 55 "$SRC"/scripts/lossy_netns.sh --loss 10 --counters "$WORK/nft.txt" -- \
  "$0" --inner "$BUILD" "$SRC" "$PORT" "$WORK" 2>"$WORK/netns.log" || fail "lossy_netns.sh: exit $?"
status=$(cat "$WORK/exit_code" 2>/dev/null)
[[ $status == 0 ]] || fail "coordinator exit ${status:-none}"
grep -q '"success":true' "$WORK/result.json" || fail "session did not succeed: $(cat "$WORK/result.json")"
read -r seen frags dropped < <(sed -nE 's/.*: ([0-9]+) UDP packets at lo \(([0-9]+) of them.*, ([0-9]+) dropped.*/\1 \2 \3/p' "$WORK/nft.txt")
[[ -n ${seen:-} ]] || fail "no nftables counters"
((frags > 0)) || fail "no IP fragments seen: is lo's MTU 1500?"
((dropped > 0)) || fail "nothing dropped"
# About 10 %: within 4 standard deviations of a binomial draw (a session is a few hundred packets).
awk -v s="$seen" -v d="$dropped" 'BEGIN { m = 0.1 * s; sd = sqrt(s * 0.09); exit !(d > m - 4 * sd && d < m + 4 * sd) }' ||
  fail "dropped $dropped of $seen packets: not about 10 %"
grep -q "re-sent .* plan request" "$WORK/coordinator.log" || fail "the coordinator did not report its resends"
grep -q '"resends":{' "$WORK/result.json" || fail "no resends in the result"
echo "loss: $(cat "$WORK/nft.txt"); $(grep -o 're-sent .*' "$WORK/coordinator.log" | tail -n 1)"
rm -rf "$WORK"
