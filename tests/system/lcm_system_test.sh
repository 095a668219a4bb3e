#!/usr/bin/env bash
# Multi-process tests of the LCM system: real grtc-sim, grtc-worker and
# grtc-coordinator processes on a udpm bus of their own (one port per test).
#   lcm_system_test.sh MODE BUILD_DIR SOURCE_DIR PORT
# MODE:
#   session      scripted guidance on scenes/bench/scene_02.xml, 2 workers: the session
#                succeeds, the log exists, grtc-replay --replan reproduces every plan
#   kill-worker  a reach planned by RRT on scene_03 (seed 3: about 5 s); the worker planning it is
#                killed with SIGKILL mid-request; the other worker takes over
#   fuzz         the session of 'session' while 1000 malformed datagrams hit every
#                channel: every process survives and counts them, the session succeeds
set -uo pipefail
MODE=$1 BUILD=$2 SRC=$3 PORT=$4
export LCM_DEFAULT_URL="udpm://239.255.76.91:$PORT?ttl=0"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/grtc-system-$MODE-XXXXXX")
PIDS=()
cleanup() {
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null; done
}
trap cleanup EXIT
fail() {
  echo "FAIL ($MODE): $*" >&2
  for f in "$WORK"/*.log; do echo "--- $f" >&2; tail -n 40 "$f" >&2; done
  exit 1
}
"$SRC"/scripts/multicast_route.sh || fail "no multicast route"

start_system() {  # scene, workers
  "$BUILD"/simulator/grtc-sim --scene "$1" 2>"$WORK/sim.log" &
  SIM=$!
  PIDS+=("$SIM")
  WORKER_PIDS=()
  for ((i = 1; i <= $2; i++)); do
    "$BUILD"/planner/grtc-worker 2>"$WORK/worker-$i.log" &
    WORKER_PIDS+=($!)
    PIDS+=($!)
  done
}

alive() { kill -0 "$1" 2>/dev/null; }

case $MODE in
  session | fuzz)
    start_system "$SRC/scenes/bench/scene_02.xml" 2
    if [[ $MODE == fuzz ]]; then
      # Start the flood once the session runs; it lasts the whole session.
      ( sleep 1; "$BUILD"/messaging/grtc-bus-fuzz --count 1000 --seed 7 --rate 400 >"$WORK/fuzz.out" 2>"$WORK/fuzz.log" ) &
      PIDS+=($!)
    fi
    "$BUILD"/planner/grtc-coordinator --source "scripted:$SRC/scenes/guidance/scene_02.jsonl" --min-workers 2 \
      --time-limit 60 --push-time-limit 10 --log-dir "$WORK" --session-id "test-$MODE" --json \
      >"$WORK/result.json" 2>"$WORK/coordinator.log"
    status=$?
    [[ $status -eq 0 ]] || fail "coordinator exit $status"
    grep -q '"success":true' "$WORK/result.json" || fail "session did not succeed: $(cat "$WORK/result.json")"
    LOG="$WORK/test-$MODE.lcmlog"
    [[ -s $LOG ]] || fail "no session log $LOG"
    if [[ $MODE == fuzz ]]; then
      wait "${PIDS[-1]}"
      alive "$SIM" || fail "grtc-sim died"
      for pid in "${WORKER_PIDS[@]}"; do alive "$pid" || fail "a worker died"; done
      cleanup
      PIDS=()
      grep -q "malformed" "$WORK/sim.log" || fail "grtc-sim counted no malformed message"
      grep -q "malformed" "$WORK/worker-1.log" || fail "worker 1 counted no malformed message"
      grep -q "malformed" "$WORK/coordinator.log" || fail "the coordinator counted no malformed message"
    fi
    # The final state: the goal in the gripper, as the state server published it.
    "$BUILD"/planner/grtc-replay "$LOG" >"$WORK/replay.txt" 2>"$WORK/replay.log" || fail "grtc-replay failed"
    grep -qi "succeeded" "$WORK/replay.txt" || fail "replay does not show a succeeded session"
    "$BUILD"/planner/grtc-replay "$LOG" --replan >"$WORK/replan.txt" 2>"$WORK/replan.log" ||
      fail "grtc-replay --replan: $(tail -n 5 "$WORK/replan.txt")"
    ;;
  kill-worker)
    start_system "$SRC/scenes/bench/scene_03.xml" 2
    printf '{"action":"reach"}\n' >"$WORK/reach.jsonl"
    "$BUILD"/planner/grtc-coordinator --source "scripted:$WORK/reach.jsonl" --min-workers 2 --time-limit 120 \
      --log-dir "$WORK" --session-id test-kill --worker-timeout 1 --no-direct --planner rrt --seed 3 --json >"$WORK/result.json" 2>"$WORK/coordinator.log" &
    COORD=$!
    PIDS+=("$COORD")
    # Wait for the reach request to go out, then kill the worker planning it.
    victim=""
    for ((t = 0; t < 300; t++)); do
      line=$(grep -m1 -- "/reach/.* -> worker-" "$WORK/coordinator.log" || true)
      if [[ -n $line ]]; then
        victim=$(sed -E 's/.* -> worker-[^ ]*-([0-9]+) .*/\1/' <<<"$line")
        break
      fi
      sleep 0.1
    done
    [[ -n $victim ]] || fail "no reach request was dispatched"
    sleep 1
    grep -q "/reach/.* <- " "$WORK/coordinator.log" && fail "the reach finished before the kill: pick a harder problem"
    kill -KILL "$victim" || fail "could not kill worker $victim"
    wait "$COORD"
    status=$?
    [[ $status -eq 0 ]] || fail "coordinator exit $status after the worker was killed"
    grep -q "stopped answering" "$WORK/coordinator.log" || fail "the coordinator did not notice the dead worker"
    grep -q '"success":true' "$WORK/result.json" || fail "session did not succeed"
    ;;
  *) echo "unknown mode $MODE" >&2; exit 2 ;;
esac
rm -rf "$WORK"
echo "ok ($MODE)"
