#!/usr/bin/env bash
# The system across the hosts of a lab on this machine (scripts/lab.sh: network namespaces,
# impaired links; docs/distributed.md, "A lab on one machine"). One udpm port per test.
#   lab_test.sh MODE BUILD_DIR SOURCE_DIR PORT
# MODE:
#   links       no GRTC process: grtc-lab-probe measures the lab's links (loss on 200-byte
#               and 5000-byte datagrams, delay and jitter, duplication, reordering, a cut)
#               against what was asked for
#   clean       scripted session on scene_02 across sim, 2 worker hosts and the console host,
#               no impairment: succeeds, every host's traffic crossed the relay
#   lossy       the same with 10 % loss and 20 +- 10 ms delay on every link
#   cut-worker  a reach (RRT, seed 3, scene_03) dispatched to a worker host whose link is then
#               cut for 3 s and restored: the request moves to the other worker, the session
#               succeeds, the cut worker is up again afterwards
#   cut-robot   plans executed by grtc-bridge (sim backend, real time) on the robot host; the
#               robot host is cut from the console host (the coordinator) for 3 s during an
#               execution: the bridge's watchdog stops it, the coordinator learns so once the
#               link is back (within 10 s), and the session ends (either way) without any
#               plan executed from a state that was not the current one, none twice
# Exit 77 (skipped) when the machine cannot make namespaces (not root, no nftables).
set -uo pipefail
MODE=$1 BUILD=$2 SRC=$3 PORT=$4
WORK=$(mktemp -d "${TMPDIR:-/tmp}/grtc-lab-$MODE-XXXXXX")
LAB=("$SRC"/scripts/lab.sh)
export GRTC_BUILD_DIR=$BUILD
LAB_PID=""
fail() {
  echo "FAIL (lab $MODE): $*" >&2
  for f in "$WORK"/run/*.log "$WORK"/*.log; do [[ -f $f ]] && { echo "--- $f" >&2; tail -n 30 "$f" >&2; }; done
  exit 1
}
# Whatever happens, no namespace of this test's lab survives it.
leftover_check() {
  local id
  id=$(grep -o '^LAB_ID=.*' "$WORK/run/lab.env" 2>/dev/null | cut -d= -f2)
  [[ -z $id ]] && return 0
  if ip netns list | grep -q "grtc-$id-"; then
    echo "FAIL (lab $MODE): namespaces of lab $id left behind: $(ip netns list | grep "grtc-$id-" | tr '\n' ' ')" >&2
    return 1
  fi
}
cleanup() {
  [[ -n $LAB_PID ]] && kill -TERM "$LAB_PID" 2>/dev/null && wait "$LAB_PID" 2>/dev/null
  [[ $MODE == links ]] && lab_down
}
trap cleanup EXIT
if [[ $(id -u) -ne 0 ]] || ! command -v nft >/dev/null; then
  echo "SKIP (lab $MODE): needs root and nftables (scripts/setup.sh)"
  exit 77
fi

json() { grep -o "\"$2\":[-0-9.]*" <<<"$1" | head -n1 | cut -d: -f2; }
# in_range NAME VALUE LO HI
in_range() { awk -v v="$2" -v lo="$3" -v hi="$4" 'BEGIN { exit !(v >= lo && v <= hi) }' || fail "$1 = $2, expected $3..$4"; }

# The session's figures, for the report.
summary() {
  local r=$WORK/run
  echo "lab $MODE: $(grep -o '"outcome":"[a-z_]*"' "$WORK/result.json"), planning $(json "$(cat "$WORK/result.json")" planning_time_s) s, lab.sh ran $LAB_WALL s"
  echo "lab $MODE: relay: $(grep 'delivered to it' "$r/relay.log" | tail -n "$(($(wc -w <<<"$HOSTS")))" | sed 's/grtc-impair-relay: //' | tr '\n' ';')"
  [[ -f $r/loss_counts.txt ]] && echo "lab $MODE: fragments dropped by nftables per receiving host: $(tr '\n' ' ' <"$r/loss_counts.txt")"
  grep -h "dropped\|counts" "$r"/coordinator.log 2>/dev/null | tail -n 3
  return 0
}

# lab_session FLAGS... -- COORDINATOR FLAGS: lab.sh in the background, LAB_PID.
lab_session() {
  "${LAB[@]}" --port "$PORT" --run-dir "$WORK/run" --seed 1 "$@" >"$WORK/result.json" 2>"$WORK/lab.log" &
  LAB_PID=$!
  LAB_START=$SECONDS
}
wait_lab() {  # the lab's exit code, within $1 s (then it is stopped: a failure)
  local t
  for ((t = 0; t < $1 * 10; t++)); do
    kill -0 "$LAB_PID" 2>/dev/null || break
    sleep 0.1
  done
  if kill -0 "$LAB_PID" 2>/dev/null; then
    kill -TERM "$LAB_PID"
    wait "$LAB_PID"
    LAB_PID=""
    fail "the session took more than $1 s"
  fi
  wait "$LAB_PID"
  LAB_STATUS=$?
  LAB_PID=""
  LAB_WALL=$((SECONDS - LAB_START))
}
wait_for() {  # PATTERN FILE SECONDS: the first matching line
  local t line
  for ((t = 0; t < $3 * 10; t++)); do
    line=$(grep -m1 -e "$1" "$2" 2>/dev/null) && { echo "$line"; return 0; }
    kill -0 "$LAB_PID" 2>/dev/null || break
    sleep 0.1
  done
  return 1
}
after_lab() {  # the lab is gone and its traffic went through the relay, both ways, every host
  leftover_check || exit 1
  grep -q "lab .* removed; logs in $WORK/run" "$WORK/lab.log" || fail "lab.sh did not say where the logs are"
  local h line
  for h in $HOSTS; do
    line=$(grep "grtc-impair-relay: $h: received" "$WORK/run/relay.log" | tail -n 1)
    [[ -n $line ]] || fail "the relay printed no counts for $h"
    [[ $h == robot ]] && continue  # nothing runs there without a bridge
    [[ $(sed -E 's/.*received ([0-9]+);.*/\1/' <<<"$line") -gt 0 ]] || fail "nothing from host $h crossed the relay: $line"
    [[ $(sed -E 's/.*delivered to it ([0-9]+),.*/\1/' <<<"$line") -gt 0 ]] || fail "nothing crossed the relay to host $h: $line"
  done
}

SCRIPTED=(--source "scripted:$SRC/scenes/guidance/scene_02.jsonl")
COORD=(--time-limit 40 --push-time-limit 10 --json --seed 1)
HOSTS="sim worker-1 worker-2 console robot"
case $MODE in
  links)
    # shellcheck source=scripts/lab_lib.sh
    source "$SRC/scripts/lab_lib.sh"
    LAB_PIDS=()
    lab_up "p$$" "$WORK/run" "a b c" 239.255.76.91 "$PORT" || fail "could not build the lab"
    lab_set_link a 0 0 0 0 0 && lab_set_link b 10 0 0 0 0 && lab_set_link c 0 20 10 5 0 || fail "lab_set_link"
    lab_start_relay "$BUILD" 1
    sleep 0.3
    probe() {  # HOST SENDER SIZE COUNT [TIMEOUT]: the receiver's JSON line (across a cut: 3 s)
      ip netns exec "$(lab_ns "$1")" "$BUILD"/tools/grtc-lab-probe receive --port "$PORT" --expect "$4" --timeout "${5:-20}" \
        --quiet 1 >"$WORK/probe-$1.json" 2>>"$WORK/probe.log" &
      local rx=$!
      sleep 0.3
      ip netns exec "$(lab_ns "$2")" "$BUILD"/tools/grtc-lab-probe send --port "$PORT" --count "$4" --size "$3" \
        --interval-ms 1 >/dev/null 2>>"$WORK/probe.log" || fail "grtc-lab-probe send failed"
      wait "$rx" || fail "grtc-lab-probe receive failed"
      cat "$WORK/probe-$1.json"
    }
    # b: 10 % of fragments lost. A 200-byte datagram is one packet; 5000 bytes are 4 fragments,
    # lost whole with 1 - 0.9^4 = 34 %. Bounds: 5 standard deviations of 1000 and 500 draws.
    r=$(probe b a 200 1000); echo "links: 10 % loss, 200 B: $r"
    in_range "loss of 200-byte datagrams" "$(json "$r" lost)" 53 147
    r=$(probe b a 5000 500); echo "links: 10 % loss, 5000 B: $r"
    in_range "loss of 5000-byte datagrams" "$(json "$r" lost)" 125 219
    # c: 20 +- 10 ms, 5 % duplicated; uniform jitter: sd 10/sqrt(3) = 5.8 ms.
    r=$(probe c a 200 1000); echo "links: 20 +- 10 ms, 5 % dup: $r"
    [[ $(json "$r" lost) -eq 0 ]] || fail "datagrams lost on a link without loss: $r"
    in_range "mean delay" "$(json "$r" mean)" 18 24
    in_range "delay sd" "$(json "$r" sd)" 4.5 7.5
    in_range "min delay" "$(json "$r" min)" 9.9 14
    in_range "duplicates" "$(json "$r" duplicates)" 20 85
    [[ $(json "$r" reordered) -gt 50 ]] || fail "jitter of 10 ms on 1 ms spacing reordered nothing: $r"
    # a: no impairment: nothing lost, under 5 ms, in order.
    r=$(probe a b 200 500); echo "links: none: $r"
    [[ $(json "$r" lost) -eq 0 && $(json "$r" duplicates) -eq 0 && $(json "$r" reordered) -eq 0 ]] || fail "a clean link impaired: $r"
    in_range "clean link delay" "$(json "$r" max)" 0 5
    # A cut: nothing either way; restored: everything again.
    lab_cut a || fail "lab_cut"
    r=$(probe a b 200 100 3); echo "links: a cut: $r"
    [[ $(json "$r" unique) -eq 0 ]] || fail "datagrams crossed a cut link: $r"
    r=$(probe b a 200 100 3)
    [[ $(json "$r" unique) -eq 0 ]] || fail "datagrams left a cut host: $r"
    lab_restore a || fail "lab_restore"
    r=$(probe a b 200 100); echo "links: a restored: $r"
    [[ $(json "$r" unique) -eq 100 ]] || fail "a restored link lost datagrams: $r"
    lab_cut a c || fail "lab_cut a c"
    sleep 0.3
    r=$(probe c a 200 100 3); echo "links: a <-> c cut: $r"
    [[ $(json "$r" unique) -eq 0 ]] || fail "datagrams crossed the cut between a and c: $r"
    r=$(probe b a 200 100)
    [[ $(json "$r" lost) -lt 40 ]] || fail "the cut between a and c cut b too: $r"
    id=$LAB_ID
    lab_down
    ip netns list | grep -q "grtc-$id-" && fail "namespaces left behind"
    ;;
  clean | lossy)
    IMPAIR=()
    [[ $MODE == lossy ]] && IMPAIR=(--loss 10 --delay 20 --jitter 10)
    lab_session --scene "$SRC/scenes/bench/scene_02.xml" --workers 2 "${SCRIPTED[@]}" "${IMPAIR[@]}" \
      -- "${COORD[@]}" --session-id "lab-$MODE"
    wait_lab 90
    summary
    [[ $LAB_STATUS -eq 0 ]] || fail "lab.sh exit $LAB_STATUS: $(cat "$WORK/result.json")"
    grep -q '"success":true' "$WORK/result.json" || fail "session did not succeed: $(cat "$WORK/result.json")"
    after_lab
    for w in worker-1 worker-2; do
      grep -q "worker $w (host .*) is up" "$WORK/run/coordinator.log" || fail "the coordinator never saw $w"
    done
    if [[ $MODE == lossy ]]; then
      grep -q "loss=10% delay=20ms jitter=10ms" "$WORK/lab.log" || fail "the lab did not report the impairments"
      drops=$(awk '{s += $2} END {print s + 0}' "$WORK/run/loss_counts.txt")
      [[ $drops -gt 0 ]] || fail "nftables dropped nothing at 10 % loss"
      grep -q "delay 20 ms +- 10 ms" "$WORK/run/relay.log" || fail "the relay did not delay"
    fi
    ;;
  cut-worker)
    printf '{"action":"reach"}\n' >"$WORK/reach.jsonl"
    lab_session --scene "$SRC/scenes/bench/scene_03.xml" --workers 2 --source "scripted:$WORK/reach.jsonl" \
      -- --time-limit 60 --json --session-id lab-cut-worker --worker-timeout 1 --no-direct --planner rrt --seed 3 \
      --interleave-reach
    line=$(wait_for "/reach/.* -> worker-" "$WORK/run/coordinator.log" 30) || fail "no reach request was dispatched"
    victim=$(sed -E 's/.* -> (worker-[0-9]+).*/\1/' <<<"$line")
    sleep 0.5
    grep -q "/reach/.* <- " "$WORK/run/coordinator.log" && fail "the reach finished before the cut: pick a harder problem"
    "${LAB[@]}" cut "$WORK/run" "$victim" || fail "lab.sh cut $victim failed"
    sleep 3
    "${LAB[@]}" restore "$WORK/run" "$victim" || fail "lab.sh restore $victim failed"
    wait_lab 90
    summary
    [[ $LAB_STATUS -eq 0 ]] || fail "lab.sh exit $LAB_STATUS after $victim was cut"
    grep -q '"success":true' "$WORK/result.json" || fail "session did not succeed"
    grep -q "worker $victim stopped answering; giving the request to another worker" "$WORK/run/coordinator.log" ||
      fail "the coordinator did not move $victim's request"
    ups=$(grep -c "worker $victim (host .*) is up" "$WORK/run/coordinator.log")
    [[ $ups -ge 2 ]] || fail "$victim was not up again after its link was restored (up $ups times)"
    echo "cut-worker: $victim cut for 3 s: request moved, up again ($ups times up)"
    after_lab
    ;;
  cut-robot)
    lab_session --scene "$SRC/scenes/bench/scene_02.xml" --workers 2 "${SCRIPTED[@]}" \
      --bridge "--backend sim --perturbation none --seed 1 --pace 1" \
      -- --time-limit 60 --push-time-limit 10 --json --seed 1 --session-id lab-cut-robot
    line=$(wait_for "accepted, .* controls" "$WORK/run/bridge.log" 40) || fail "the bridge accepted no plan"
    "${LAB[@]}" cut "$WORK/run" robot console || fail "lab.sh cut robot console failed"
    sleep 3
    "${LAB[@]}" restore "$WORK/run" robot console || fail "lab.sh restore failed"
    # Resuming cleanly: the coordinator learns how the stopped execution ended once it hears
    # the robot again, rather than waiting out its execution timeout or the session's budget.
    wait_for "/e[0-9]*: failed: watchdog -> state" "$WORK/run/coordinator.log" 10 >/dev/null ||
      fail "10 s after the link came back the coordinator had logged no 'failed: watchdog' for the execution the bridge stopped ($(grep -o "exec [^ ]* '[^']*': stopped: watchdog.*" "$WORK/run/bridge.log" | head -n 1))"
    wait_lab 90
    summary
    [[ $LAB_STATUS -eq 0 || $LAB_STATUS -eq 1 ]] || fail "lab.sh exit $LAB_STATUS"
    B=$WORK/run/bridge.log
    grep -q "stopped: watchdog" "$B" || fail "the bridge's watchdog did not stop the robot"
    # Every accepted plan started from the state adopted last (the current one), and no
    # execution ran twice.
    current="" n=0
    while IFS= read -r l; do
      if [[ $l =~ adopted\ as\ state\ ([0-9]+) ]]; then
        current=${BASH_REMATCH[1]}
      elif [[ $l =~ exec\ ([^ ]+)\ .*accepted,.*from\ state\ ([0-9]+) ]]; then
        n=$((n + 1))
        [[ ${BASH_REMATCH[2]} == "$current" ]] || fail "exec ${BASH_REMATCH[1]} ran from state ${BASH_REMATCH[2]}, current $current"
      fi
    done <"$B"
    [[ $n -ge 1 ]] || fail "no execution accepted"
    dups=$(grep -o "exec [^ ]* '[^']*': accepted" "$B" | sort | uniq -d)
    [[ -z $dups ]] && echo "cut-robot: $n executions, each from the current state" || fail "executed twice: $dups"
    outcome=$(grep -o '"outcome":"[a-z_]*"' "$WORK/result.json" | cut -d'"' -f4)
    reason=$(grep -o '"failure_reason":"[^"]*"' "$WORK/result.json" | cut -d'"' -f4)
    echo "cut-robot: outcome $outcome ${reason:+($reason)}, exit $LAB_STATUS"
    [[ -n $outcome ]] || fail "no outcome: $(cat "$WORK/result.json")"
    after_lab
    ;;
  *) echo "unknown mode $MODE" >&2; exit 2 ;;
esac
# LAB_TEST_KEEP=1 keeps the logs of a passing run too.
if [[ -n ${LAB_TEST_KEEP:-} ]]; then echo "logs kept in $WORK"; else rm -rf "$WORK"; fi
echo "ok (lab $MODE)"
