#!/usr/bin/env bash
# Multi-process tests of the LCM system: real grtc-sim, grtc-worker and
# grtc-coordinator processes on a udpm bus of their own (one port per test).
#   lcm_system_test.sh MODE BUILD_DIR SOURCE_DIR PORT
# MODE:
#   session      scripted guidance on scenes/bench/scene_02.xml, 2 workers: the session
#                succeeds, the log exists, grtc-replay --replan reproduces every plan
#   kill-worker  a reach planned by RRT on scene_03 (seed 3: about 5 s; one reach request: no
#                reach beside it); the worker planning it is killed with SIGKILL mid-request; the
#                other worker takes over
#   fuzz         the session of 'session' while 1000 malformed datagrams hit every
#                channel: every process survives and counts them, the session succeeds
#   restart      grtc-sim with --state-file, 2 workers, scene_03; a coordinator (RRT reach, seed 3)
#                is killed with SIGKILL once its reach is dispatched; a second coordinator (new
#                session) succeeds, cancelling the left-over request unless it finished first;
#                grtc-sim is then killed with SIGKILL and restarted with the same state file: it
#                resumes the state the second session left, a third coordinator starts from it
#   bridge       grtc-sim --executor bridge and grtc-bridge (sim backend, strong perturbation, a
#                2 cm deviation limit) on scene_02 with scripted guidance: the bridge stops an
#                execution for deviation, the coordinator plans again from the observed state,
#                and the session ends in success or in a failure classified as Table II does
#   auth         the session of 'session' with a lab key (grtc-keygen; every process --key) while
#                grtc-bus-fuzz --mutate with another key republishes a bit-flipped copy of every
#                datagram (forged codes on well-formed messages) and an unsigned grtc-bus-fuzz
#                floods every channel: the session succeeds, every node drops the forgeries as
#                unauthenticated, the coordinator registers no phantom worker, and grtc-replay
#                --key counts the logged forgeries unauthenticated and replays the session's outcome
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

start_system() {  # scene, workers, [more grtc-sim flags]
  "$BUILD"/simulator/grtc-sim --scene "$1" "${@:3}" 2>"$WORK/sim.log" &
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
      # The flood (1000 datagrams at 100/s: 10 s) starts with the coordinator
      # and outlasts the whole session (about 1 s, start-up included).
      "$BUILD"/messaging/grtc-bus-fuzz --count 1000 --seed 7 --rate 100 >"$WORK/fuzz.out" 2>"$WORK/fuzz.log" &
      FUZZ=$!
      PIDS+=("$FUZZ")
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
      alive "$FUZZ" || fail "the flood ended before the session did: it did not cover the session"
      wait "$FUZZ" || fail "grtc-bus-fuzz failed"
      alive "$SIM" || fail "grtc-sim died"
      for pid in "${WORKER_PIDS[@]}"; do alive "$pid" || fail "a worker died"; done
      cleanup
      PIDS=()
      grep -q "malformed" "$WORK/sim.log" || fail "grtc-sim counted no malformed message"
      grep -q "malformed" "$WORK/worker-1.log" || fail "worker 1 counted no malformed message"
      grep -q "malformed" "$WORK/coordinator.log" || fail "the coordinator counted no malformed message"
    fi
    # The final state: the goal in the gripper, as the state server published it.
    "$BUILD"/planner/grtc-replay "$LOG" --json >"$WORK/replay.json" 2>"$WORK/replay.log" || fail "grtc-replay failed"
    grep -q '"state":"succeeded"' "$WORK/replay.json" || fail "the log's last session status is not 'succeeded'"
    grep -q '"final_world":{"goal_grasped":true' "$WORK/replay.json" ||
      fail "the state server's last world state does not have the goal in the gripper"
    "$BUILD"/planner/grtc-replay "$LOG" --replan >"$WORK/replan.txt" 2>"$WORK/replan.log" ||
      fail "grtc-replay --replan: $(tail -n 5 "$WORK/replan.txt")"
    ;;
  kill-worker)
    start_system "$SRC/scenes/bench/scene_03.xml" 2
    printf '{"action":"reach"}\n' >"$WORK/reach.jsonl"
    "$BUILD"/planner/grtc-coordinator --source "scripted:$WORK/reach.jsonl" --min-workers 2 --time-limit 120 \
      --log-dir "$WORK" --session-id test-kill --worker-timeout 1 --no-direct --planner rrt --seed 3 --interleave-reach \
      --json >"$WORK/result.json" 2>"$WORK/coordinator.log" &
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
  restart)
    STATE="$WORK/sim_state.json"
    start_system "$SRC/scenes/bench/scene_03.xml" 2 --state-file "$STATE"
    printf '{"action":"reach"}\n' >"$WORK/reach.jsonl"
    COORD_FLAGS=(--source "scripted:$WORK/reach.jsonl" --min-workers 2 --log-dir "$WORK" --no-direct --planner rrt
      --seed 3 --json)
    # (i) The first coordinator dies (SIGKILL) with its reach being planned.
    "$BUILD"/planner/grtc-coordinator "${COORD_FLAGS[@]}" --time-limit 120 --session-id test-restart-1 \
      >"$WORK/result-1.json" 2>"$WORK/coordinator-1.log" &
    COORD=$!
    PIDS+=("$COORD")
    dispatched=""
    for ((t = 0; t < 300; t++)); do
      dispatched=$(grep -m1 -- "/reach/.* -> worker-" "$WORK/coordinator-1.log" || true)
      [[ -n $dispatched ]] && break
      sleep 0.1
    done
    [[ -n $dispatched ]] || fail "the first coordinator dispatched no reach request"
    kill -KILL "$COORD" || fail "could not kill the first coordinator"
    wait "$COORD" 2>/dev/null
    alive "$SIM" || fail "grtc-sim died with the first coordinator"
    for pid in "${WORKER_PIDS[@]}"; do alive "$pid" || fail "a worker died with the first coordinator"; done
    # The second session: from the server's current state, the left-over request cancelled
    # (or already finished by its worker, which then is free again).
    "$BUILD"/planner/grtc-coordinator "${COORD_FLAGS[@]}" --time-limit 120 --session-id test-restart-2 \
      >"$WORK/result-2.json" 2>"$WORK/coordinator-2.log"
    status=$?
    [[ $status -eq 0 ]] || fail "second coordinator exit $status"
    grep -q '"success":true' "$WORK/result-2.json" || fail "the second session did not succeed: $(cat "$WORK/result-2.json")"
    if grep -q "left over from session test-restart-1" "$WORK/coordinator-2.log"; then
      echo "restart: the second coordinator cancelled the first session's reach"
    elif grep -h "finished test-restart-1/" "$WORK"/worker-*.log | grep -qv ": cancelled in"; then
      echo "restart: the first session's reach finished before the second session started"
    else
      fail "the first session's reach was neither cancelled by the second coordinator nor finished by a worker"
    fi
    grep -q "executing 'reach'" "$WORK/coordinator-2.log" || fail "the second session executed no reach"
    # (ii) grtc-sim dies (SIGKILL) and comes back from its state file at the state it had.
    state_id=$(grep -o '"state_id":[0-9]*' "$STATE" | head -n 1 | cut -d: -f2)
    [[ -n $state_id && $state_id -gt 1 ]] || fail "state file $STATE holds state '${state_id}', not one after the reach"
    reached=$(grep -o "done -> state [0-9]*" "$WORK/coordinator-2.log" | tail -n 1 | awk '{print $NF}')
    [[ $reached == "$state_id" ]] || fail "the second session ended at state '$reached', the state file holds $state_id"
    kill -KILL "$SIM" || fail "could not kill grtc-sim"
    wait "$SIM" 2>/dev/null
    "$BUILD"/simulator/grtc-sim --scene "$SRC/scenes/bench/scene_03.xml" --state-file "$STATE" 2>"$WORK/sim-2.log" &
    SIM=$!
    PIDS+=("$SIM")
    resumed=""
    for ((t = 0; t < 100; t++)); do
      resumed=$(grep -m1 "resumed at state" "$WORK/sim-2.log" || true)
      [[ -n $resumed ]] && break
      sleep 0.1
    done
    [[ -n $resumed ]] || fail "the restarted grtc-sim did not resume from $STATE"
    grep -q "resumed at state $state_id\b" <<<"$resumed" || fail "restarted grtc-sim: '$resumed', expected state $state_id"
    alive "$SIM" || fail "the restarted grtc-sim died"
    for pid in "${WORKER_PIDS[@]}"; do alive "$pid" || fail "a worker died when grtc-sim was restarted"; done
    # A third session starts from what the restarted server publishes: the resumed state.
    "$BUILD"/planner/grtc-coordinator "${COORD_FLAGS[@]}" --time-limit 30 --session-id test-restart-3 \
      >"$WORK/result-3.json" 2>"$WORK/coordinator-3.log"
    status=$?
    grep -q "session test-restart-3 starts on .* from state $state_id " "$WORK/coordinator-3.log" ||
      fail "the third session did not start from the resumed state $state_id (exit $status)"
    [[ $status -eq 0 ]] || fail "third coordinator exit $status"
    grep -q '"success":true' "$WORK/result-3.json" || fail "the third session did not succeed: $(cat "$WORK/result-3.json")"
    alive "$SIM" || fail "the restarted grtc-sim died in the third session"
    for pid in "${WORKER_PIDS[@]}"; do alive "$pid" || fail "a worker died in the third session"; done
    ;;
  bridge)
    start_system "$SRC/scenes/bench/scene_02.xml" 2 --executor bridge
    "$BUILD"/robot_bridge/grtc-bridge --backend sim --perturbation strong --seed 1 --deviation-limit 0.02 \
      2>"$WORK/bridge.log" &
    BRIDGE=$!
    PIDS+=("$BRIDGE")
    "$BUILD"/planner/grtc-coordinator --executor bridge --source "scripted:$SRC/scenes/guidance/scene_02.jsonl" \
      --min-workers 2 --time-limit 20 --push-time-limit 10 --log-dir "$WORK" --session-id test-bridge --json \
      --shelf-clearance 0.003 --grasp-margin 0.008 --grasp-lateral-margin 0.003 \
      >"$WORK/result.json" 2>"$WORK/coordinator.log"
    status=$?
    # Margins for a robot: every request went out margined, and the workers planned with them.
    stats=$("$BUILD"/planner/grtc-replay --stats "$WORK"/test-bridge*.lcmlog) || fail "grtc-replay --stats failed"
    grep -q "| GRTC_PLAN_REQUEST_MARGINED | margined_plan_request_t | [1-9]" <<<"$stats" ||
      fail "no margined plan requests in the log: $stats"
    grep -q "| GRTC_PLAN_REQUEST |" <<<"$stats" && fail "plain plan requests in a session with margins"
    grep -q "margins: shelf 0.003 m, grasp depth 0.008 m, lateral 0.003 m" "$WORK"/worker-*.log ||
      fail "no worker planned with the margins"
    [[ $status -eq 0 || $status -eq 1 ]] || fail "coordinator exit $status"
    grep -q "start observed: adopted as state 2" "$WORK/bridge.log" || fail "the start state was not observed and adopted"
    grep -q "session test-bridge starts on .* from state 2 " "$WORK/coordinator.log" ||
      fail "the session did not start from the observed start state"
    grep -q "stopped: deviation" "$WORK/bridge.log" || fail "the bridge stopped no execution for deviation"
    # After the stop, the coordinator planned again, from the state the bridge observed.
    failed_at=$(grep -n -m1 "failed: deviation -> state" "$WORK/coordinator.log" | cut -d: -f1)
    [[ -n $failed_at ]] || fail "the coordinator did not see the execution fail with 'deviation'"
    observed=$(grep -m1 -o "failed: deviation -> state [0-9]*" "$WORK/coordinator.log" | awk '{print $NF}')
    tail -n +"$failed_at" "$WORK/coordinator.log" | grep -q -- "-> worker-.*from state\|/reach/.* -> worker-\|/approach/.* -> worker-" ||
      fail "no planning request after the failed execution"
    grep -q "adopted as state $observed" "$WORK/sim.log" || fail "grtc-sim did not adopt the observation as state $observed"
    outcome=$(grep -o '"outcome":"[a-z_]*"' "$WORK/result.json" | cut -d'"' -f4)
    reason=$(grep -o '"failure_reason":[^,]*' "$WORK/result.json" | cut -d: -f2-)
    case $outcome in
      success) [[ $status -eq 0 ]] || fail "outcome success but exit $status" ;;
      execution_failure) grep -q 'execute:' <<<"$reason" || fail "execution_failure with reason $reason" ;;
      planning_failure) grep -q 'execute:' <<<"$reason" && fail "planning_failure with reason $reason" ;;
      *) fail "no Table II outcome in $(cat "$WORK/result.json")" ;;
    esac
    echo "bridge: outcome $outcome ($reason)"
    alive "$BRIDGE" || fail "grtc-bridge died"
    ;;
  auth)
    "$BUILD"/messaging/grtc-keygen "$WORK/lab.key" >/dev/null || fail "grtc-keygen failed"
    "$BUILD"/messaging/grtc-keygen "$WORK/wrong.key" >/dev/null || fail "grtc-keygen failed"
    [[ $(stat -c %a "$WORK/lab.key") == 600 ]] || fail "grtc-keygen wrote mode $(stat -c %a "$WORK/lab.key")"
    export GRTC_KEY_FILE="$WORK/lab.key"  # sim, workers and coordinator take it from here
    start_system "$SRC/scenes/bench/scene_02.xml" 2
    # Forgeries: bit-flipped copies of everything signed with another key, and the hostile
    # datagrams of every kind unsigned (1000 at 100/s: they outlast the session).
    "$BUILD"/messaging/grtc-bus-fuzz --mutate --key "$WORK/wrong.key" --count 1000000000 --seed 3 \
      >"$WORK/mutate.out" 2>"$WORK/mutate.log" &
    MUTATE=$!
    PIDS+=("$MUTATE")
    sleep 1  # the copies of the scene, states and heartbeats first
    env -u GRTC_KEY_FILE "$BUILD"/messaging/grtc-bus-fuzz --count 1000 --seed 7 --rate 100 \
      >"$WORK/fuzz.out" 2>"$WORK/fuzz.log" &
    FUZZ=$!
    PIDS+=("$FUZZ")
    "$BUILD"/planner/grtc-coordinator --source "scripted:$SRC/scenes/guidance/scene_02.jsonl" --min-workers 2 \
      --time-limit 60 --push-time-limit 10 --log-dir "$WORK" --session-id test-auth --json \
      >"$WORK/result.json" 2>"$WORK/coordinator.log"
    status=$?
    [[ $status -eq 0 ]] || fail "coordinator exit $status"
    grep -q '"success":true' "$WORK/result.json" || fail "session did not succeed: $(cat "$WORK/result.json")"
    alive "$FUZZ" || fail "the unsigned flood ended before the session did"
    alive "$MUTATE" || fail "grtc-bus-fuzz --mutate died"
    kill -TERM "$MUTATE"
    wait "$MUTATE" || fail "grtc-bus-fuzz --mutate failed: $(cat "$WORK/mutate.log")"
    copies=$(grep -o "sent [0-9]* bit-flipped" "$WORK/mutate.out" | awk '{print $2}')
    [[ ${copies:-0} -gt 100 ]] || fail "grtc-bus-fuzz --mutate sent ${copies:-no} copies: $(cat "$WORK/mutate.out")"
    wait "$FUZZ" || fail "grtc-bus-fuzz failed"
    alive "$SIM" || fail "grtc-sim died"
    for pid in "${WORKER_PIDS[@]}"; do alive "$pid" || fail "a worker died"; done
    cleanup
    PIDS=()
    for f in coordinator sim worker-1 worker-2; do
      grep -q "no lab key" "$WORK/$f.log" && fail "$f ran without the key"
      grep -q "lab key $WORK/lab.key: messages signed and checked" "$WORK/$f.log" || fail "$f did not use the key"
      grep -q "dropped unauthenticated message" "$WORK/$f.log" || fail "$f dropped nothing as unauthenticated"
      grep -q "dropped \(malformed\|invalid\) message" "$WORK/$f.log" &&
        fail "$f decoded a datagram that was not signed with the key"
    done
    # Logged: the first five of each channel, then every 100th.
    grep -q "dropped unauthenticated message .*: wrong authentication code" "$WORK"/{coordinator,sim,worker-*}.log ||
      fail "no forged copy was logged as unauthenticated"
    grep -q "dropped unauthenticated message .*: no authentication code" "$WORK"/{coordinator,sim,worker-*}.log ||
      fail "no unsigned datagram was logged as unauthenticated"
    grep -q "GRTC_WORKER_HEARTBEAT: [^;]*unauthenticated" "$WORK/coordinator.log" ||
      fail "the coordinator's counts show no unauthenticated heartbeat"
    # No phantom worker: the only workers up are the two real ones.
    ups=$(grep -o "worker [^ ]* (host [^,]*, pid [0-9]*) is up" "$WORK/coordinator.log" | sort -u)
    [[ $(wc -l <<<"$ups") -eq 2 ]] || fail "workers up: $ups"
    for pid in "${WORKER_PIDS[@]}"; do grep -q "pid $pid) is up" <<<"$ups" || fail "worker $pid not up: $ups"; done
    # The session log holds the forgeries as they arrived; read with the key,
    # they are counted and left out, and the outcome is the session's.
    LOG=$(ls "$WORK"/test-auth*.lcmlog 2>/dev/null | head -n 1)
    [[ -n "$LOG" ]] || fail "no session log in $WORK"
    env -u GRTC_KEY_FILE "$BUILD"/planner/grtc-replay "$LOG" --key "$WORK/lab.key" --json >"$WORK/replay.json" \
      2>"$WORK/replay.log" || fail "grtc-replay --key failed: $(cat "$WORK/replay.log")"
    grep -qE '"unauthenticated":[1-9][0-9]*' "$WORK/replay.json" || fail "grtc-replay --key counted no unauthenticated event"
    grep -q '"state":"succeeded"' "$WORK/replay.json" || fail "grtc-replay --key: outcome not succeeded: $(head -c 600 "$WORK/replay.json")"
    ;;
  *) echo "unknown mode $MODE" >&2; exit 2 ;;
esac
rm -rf "$WORK"
echo "ok ($MODE)"
