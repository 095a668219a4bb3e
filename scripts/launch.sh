#!/usr/bin/env bash
# Starts a whole GRTC system on this machine: the state server (grtc-sim), one
# planning worker per core (grtc-worker) and a coordinator running one
# Guided-RTC session; the session's progress is printed here, every process's
# log goes to the run directory. Ctrl-C stops all of them.
#
#   scripts/launch.sh --scene FILE [--workers N] [--source SPEC] [--lcm-url URL]
#                     [--run-dir DIR] [--key FILE] [--no-coordinator] [--console]
#                     [--bridge "BRIDGE-FLAGS"] [-- COORDINATOR-FLAGS...]
#
#   --workers N       planning workers on this machine (default: one per core)
#   --source SPEC     heuristic (default), heuristic-paper, scripted:FILE, console
#   --lcm-url URL     default $LCM_DEFAULT_URL or udpm://239.255.76.91:7691?ttl=0
#   --run-dir DIR     process logs and the session log (default runs/<UTC time>)
#   --key FILE        the lab key every process signs and checks with (default $GRTC_KEY_FILE,
#                     else a fresh one, DIR/lab.key: copy it to processes on other machines;
#                     docs/distributed.md, "The lab key")
#   --no-coordinator  only sim and workers (a coordinator or console elsewhere)
#   --console         the operator guides: --source console, grtc-console full screen
#                     here (the coordinator's log goes to the run directory)
#   --bridge FLAGS    plans run on a robot through grtc-bridge (FLAGS, one word list, e.g.
#                     "--backend sim --perturbation mild --seed 3"; "" for the defaults):
#                     grtc-sim only adopts what the bridge observes, the coordinator plans
#                     every action from it (docs/bridge.md)
# Anything after -- goes to grtc-coordinator (--seed, --time-limit, --race, ...).
# Exit code: the coordinator's (0 goal reached, 1 not, 2 bad input, 4 no system);
# 130 after Ctrl-C. More workers on other machines: docs/distributed.md.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${GRTC_BUILD_DIR:-build}
SCENE=""
WORKERS=$(nproc)
SOURCE=heuristic
URL=${LCM_DEFAULT_URL:-"udpm://239.255.76.91:7691?ttl=0"}
RUN_DIR=""
KEY=${GRTC_KEY_FILE:-}
COORDINATOR=1
CONSOLE=0
BRIDGE=0
BRIDGE_FLAGS=""
EXTRA=()
while (($#)); do
  case "$1" in
    --scene) SCENE=$2; shift 2 ;;
    --workers) WORKERS=$2; shift 2 ;;
    --source) SOURCE=$2; shift 2 ;;
    --lcm-url) URL=$2; shift 2 ;;
    --run-dir) RUN_DIR=$2; shift 2 ;;
    --key) KEY=$2; shift 2 ;;
    --no-coordinator) COORDINATOR=0; shift ;;
    --console) CONSOLE=1; SOURCE=console; shift ;;
    --bridge) BRIDGE=1; BRIDGE_FLAGS=$2; shift 2 ;;
    --) shift; EXTRA=("$@"); break ;;
    *) echo "launch.sh: unknown option '$1' (see the comment at the top of scripts/launch.sh)" >&2; exit 2 ;;
  esac
done
[[ -n $SCENE ]] || { echo "launch.sh: --scene FILE is required" >&2; exit 2; }
[[ -r $SCENE ]] || { echo "launch.sh: scene $SCENE: cannot read" >&2; exit 2; }
[[ $WORKERS =~ ^[0-9]+$ && $WORKERS -ge 1 ]] || { echo "launch.sh: --workers must be a positive integer, got '$WORKERS'" >&2; exit 2; }
for tool in simulator/grtc-sim planner/grtc-worker planner/grtc-coordinator operator_console/grtc-console \
  robot_bridge/grtc-bridge messaging/grtc-keygen; do
  [[ -x $BIN/$tool ]] || { echo "launch.sh: $BIN/$tool is missing: run scripts/setup.sh first" >&2; exit 2; }
done
RUN_DIR=${RUN_DIR:-runs/$(date -u +%Y%m%d-%H%M%S)}
mkdir -p "$RUN_DIR"
export LCM_DEFAULT_URL=$URL
if [[ -z $KEY ]]; then
  KEY=$RUN_DIR/lab.key
  "$BIN"/messaging/grtc-keygen "$KEY" >/dev/null || exit 2
  echo "launch.sh: a fresh lab key for this run: $KEY (processes elsewhere: --key a copy of it)" >&2
fi
[[ -r $KEY ]] || { echo "launch.sh: lab key $KEY: cannot read" >&2; exit 2; }
export GRTC_KEY_FILE=$KEY  # every process below signs and checks with it
[[ $URL == udpm://* ]] && scripts/multicast_route.sh

PIDS=()
stop_all() {
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  PIDS=()
}
trap 'echo "launch.sh: stopping" >&2; stop_all; exit 130' INT TERM

EXECUTOR=(--executor sim)
((BRIDGE == 1)) && EXECUTOR=(--executor bridge)
"$BIN"/simulator/grtc-sim --scene "$SCENE" --state-file "$RUN_DIR/sim_state.json" "${EXECUTOR[@]}" 2>"$RUN_DIR/sim.log" &
PIDS+=($!)
if ((BRIDGE == 1)); then
  # shellcheck disable=SC2086  # the flags are a word list on purpose
  "$BIN"/robot_bridge/grtc-bridge $BRIDGE_FLAGS 2>"$RUN_DIR/bridge.log" &
  PIDS+=($!)
  echo "launch.sh: grtc-bridge $BRIDGE_FLAGS executes the plans (log $RUN_DIR/bridge.log)" >&2
fi
for ((i = 1; i <= WORKERS; i++)); do
  "$BIN"/planner/grtc-worker 2>"$RUN_DIR/worker-$i.log" &
  PIDS+=($!)
done
echo "launch.sh: grtc-sim ($SCENE) and $WORKERS worker(s) on $URL; logs in $RUN_DIR" >&2

if ((COORDINATOR == 0)); then
  echo "launch.sh: no coordinator; Ctrl-C stops the system" >&2
  wait
  exit 0
fi
status=0
if ((CONSOLE == 1)); then
  "$BIN"/planner/grtc-coordinator --source console --min-workers "$WORKERS" --log-dir "$RUN_DIR" "${EXECUTOR[@]}" "${EXTRA[@]}" \
    >"$RUN_DIR/coordinator.out" 2>"$RUN_DIR/coordinator.log" &
  PIDS=("$!" "${PIDS[@]}")
  "$BIN"/operator_console/grtc-console --log-file "$RUN_DIR/console.log" || true
  # The operator quit: a finished session has its result; an unfinished one is stopped.
  kill -TERM "${PIDS[0]}" 2>/dev/null || true
  wait "${PIDS[0]}" || status=$?
  cat "$RUN_DIR/coordinator.out"
  stop_all
  exit $status
fi
"$BIN"/planner/grtc-coordinator --source "$SOURCE" --min-workers "$WORKERS" --log-dir "$RUN_DIR" "${EXECUTOR[@]}" "${EXTRA[@]}" &
# The coordinator goes first on Ctrl-C: it cancels its requests and logs the end.
PIDS=("$!" "${PIDS[@]}")
wait "${PIDS[0]}" || status=$?
stop_all
exit $status
