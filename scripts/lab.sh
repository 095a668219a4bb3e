#!/usr/bin/env bash
# A lab of hosts on this machine (network namespaces, one per host: sim, worker-1..N,
# console, robot), their links impaired, and one GRTC session across them: grtc-sim on
# `sim`, one grtc-worker per worker host, grtc-coordinator (and grtc-console with --console)
# on `console`, grtc-bridge (and grtc-robot-sim with --robot-sim) on `robot` with --bridge.
# LCM runs at ttl=1 between the hosts. Everything is torn down at the end, on Ctrl-C and on
# failure; the logs stay in the run directory. docs/distributed.md, "A lab on one machine".
#
#   scripts/lab.sh --scene FILE [--workers N] [--source SPEC] [--port P] [--run-dir DIR]
#                  [--key FILE] [--seed S] [--preset NAME] [--loss PCT] [--delay MS]
#                  [--jitter MS] [--dup PCT] [--reorder PCT] [--link HOST:KEY=V,...]
#                  [--impair-with auto|netem|relay] [--bridge "FLAGS"] [--robot-sim "FLAGS"]
#                  [--console] [--hold] [-- COORDINATOR-FLAGS...]
#   scripts/lab.sh cut RUN_DIR HOST [OTHER]      HOST's link silent (with OTHER: only between them)
#   scripts/lab.sh restore RUN_DIR HOST [OTHER]  undoes a cut
#
#   --workers N     worker hosts (default 2)
#   --source SPEC   heuristic (default), heuristic-paper, scripted:FILE, console
#   --port P        the udpm port (group 239.255.76.91; default 7692); tests use their own
#   --run-dir DIR   logs (default runs/lab-<UTC time>); DIR/lab.env names the lab's namespaces
#   --key FILE      the lab key (default: a fresh one, DIR/lab.key)
#   --seed S        the relay's seed (default: drawn, recorded in DIR/relay.log and DIR/lab.env)
#   --preset NAME   every link: none (default), lan (1 +- 0.5 ms), wifi (2 % loss, 5 +- 3 ms),
#                   lossy (10 % loss, 20 +- 10 ms), bad (20 % loss, 50 +- 25 ms, 1 % dup,
#                   5 % reorder); --loss etc. after it override its figures
#   --loss PCT --delay MS --jitter MS --dup PCT --reorder PCT   every link
#   --link HOST:loss=P,delay=MS,jitter=MS,dup=P,reorder=P        one host's link (repeatable)
#   --impair-with   netem (the kernel's qdisc), relay (nftables loss + grtc-impair-relay), or
#                   auto (default: netem when the kernel has it)
#   --bridge FLAGS  plans run on the robot host through grtc-bridge (e.g. "--backend sim --pace 1")
#   --robot-sim FLAGS  also grtc-robot-sim on the robot host (for grtc-bridge --backend lcm)
#   --console       the operator guides from grtc-console in this terminal (--source console)
#   --hold          after the session, keep the lab up until Ctrl-C
# Anything after -- goes to grtc-coordinator (--seed, --time-limit, --json, ...).
# Exit code: the coordinator's (0 goal reached, 1 not, 2 bad input, 4 no system); 5 the lab
# could not be built (not root, no nftables, ...); 130 after Ctrl-C.
set -uo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lab_lib.sh
source scripts/lab_lib.sh
BIN=${GRTC_BUILD_DIR:-build}

if [[ ${1:-} == cut || ${1:-} == restore ]]; then
  [[ $# -ge 3 && $# -le 4 ]] || { echo "lab.sh: $1 RUN_DIR HOST [OTHER]" >&2; exit 2; }
  lab_load "$2" || exit 2
  "lab_$1" "$3" "${4:-}" || exit 2
  exit 0
fi

SCENE="" WORKERS=2 SOURCE=heuristic PORT=7692 RUN_DIR="" KEY=${GRTC_KEY_FILE:-} SEED=""
IMPAIR=auto BRIDGE=0 BRIDGE_FLAGS="" ROBOT_SIM=0 ROBOT_SIM_FLAGS="" CONSOLE=0 HOLD=0
LOSS=0 DELAY=0 JITTER=0 DUP=0 REORDER=0
LINKS=()
EXTRA=()
preset() {
  case $1 in
    none) LOSS=0 DELAY=0 JITTER=0 DUP=0 REORDER=0 ;;
    lan) LOSS=0 DELAY=1 JITTER=0.5 DUP=0 REORDER=0 ;;
    wifi) LOSS=2 DELAY=5 JITTER=3 DUP=0 REORDER=0 ;;
    lossy) LOSS=10 DELAY=20 JITTER=10 DUP=0 REORDER=0 ;;
    bad) LOSS=20 DELAY=50 JITTER=25 DUP=1 REORDER=5 ;;
    *) echo "lab.sh: unknown preset '$1' (none, lan, wifi, lossy, bad)" >&2; exit 2 ;;
  esac
}
while (($#)); do
  case "$1" in
    --scene) SCENE=$2; shift 2 ;;
    --workers) WORKERS=$2; shift 2 ;;
    --source) SOURCE=$2; shift 2 ;;
    --port) PORT=$2; shift 2 ;;
    --run-dir) RUN_DIR=$2; shift 2 ;;
    --key) KEY=$2; shift 2 ;;
    --seed) SEED=$2; shift 2 ;;
    --preset) preset "$2"; shift 2 ;;
    --loss) LOSS=$2; shift 2 ;;
    --delay) DELAY=$2; shift 2 ;;
    --jitter) JITTER=$2; shift 2 ;;
    --dup) DUP=$2; shift 2 ;;
    --reorder) REORDER=$2; shift 2 ;;
    --link) LINKS+=("$2"); shift 2 ;;
    --impair-with) IMPAIR=$2; shift 2 ;;
    --bridge) BRIDGE=1; BRIDGE_FLAGS=$2; shift 2 ;;
    --robot-sim) ROBOT_SIM=1; ROBOT_SIM_FLAGS=$2; shift 2 ;;
    --console) CONSOLE=1; SOURCE=console; shift ;;
    --hold) HOLD=1; shift ;;
    --) shift; EXTRA=("$@"); break ;;
    *) echo "lab.sh: unknown option '$1' (see the comment at the top of scripts/lab.sh)" >&2; exit 2 ;;
  esac
done
bad() { echo "lab.sh: $*" >&2; exit 2; }
[[ -n $SCENE ]] || bad "--scene FILE is required"
[[ -r $SCENE ]] || bad "scene $SCENE: cannot read"
[[ $WORKERS =~ ^[0-9]+$ && $WORKERS -ge 1 && $WORKERS -le 16 ]] || bad "--workers must be 1..16, got '$WORKERS'"
[[ $PORT =~ ^[0-9]+$ && $PORT -ge 1024 && $PORT -le 65535 ]] || bad "--port must be 1024..65535, got '$PORT'"
[[ -z $SEED || $SEED =~ ^[0-9]+$ ]] || bad "--seed must be a non-negative integer, got '$SEED'"
[[ $IMPAIR =~ ^(auto|netem|relay)$ ]] || bad "--impair-with must be auto, netem or relay, got '$IMPAIR'"
lab_valid_pct --loss "$LOSS" && lab_valid_ms --delay "$DELAY" && lab_valid_ms --jitter "$JITTER" &&
  lab_valid_pct --dup "$DUP" && lab_valid_pct --reorder "$REORDER" || exit 2
HOSTS="sim"
for ((i = 1; i <= WORKERS; i++)); do HOSTS+=" worker-$i"; done
HOSTS+=" console robot"
# Per host: loss delay jitter dup reorder, every link's figures unless --link says otherwise.
declare -A LINK
for h in $HOSTS; do LINK[$h]="$LOSS $DELAY $JITTER $DUP $REORDER"; done
for spec in "${LINKS[@]}"; do
  h=${spec%%:*}
  [[ " $HOSTS " == *" $h "* && $spec == *:* ]] || bad "--link '$spec': HOST:KEY=V,... with HOST one of: $HOSTS"
  read -r l d j u o <<<"${LINK[$h]}"
  IFS=, read -ra kvs <<<"${spec#*:}"
  for kv in "${kvs[@]}"; do
    k=${kv%%=*} v=${kv#*=}
    case $k in
      loss) lab_valid_pct "--link $h loss" "$v" || exit 2; l=$v ;;
      delay) lab_valid_ms "--link $h delay" "$v" || exit 2; d=$v ;;
      jitter) lab_valid_ms "--link $h jitter" "$v" || exit 2; j=$v ;;
      dup) lab_valid_pct "--link $h dup" "$v" || exit 2; u=$v ;;
      reorder) lab_valid_pct "--link $h reorder" "$v" || exit 2; o=$v ;;
      *) bad "--link '$spec': unknown impairment '$k' (loss, delay, jitter, dup, reorder)" ;;
    esac
  done
  LINK[$h]="$l $d $j $u $o"
done
for tool in simulator/grtc-sim planner/grtc-worker planner/grtc-coordinator messaging/grtc-keygen tools/grtc-impair-relay; do
  [[ -x $BIN/$tool ]] || bad "$BIN/$tool is missing: run scripts/setup.sh first"
done
((BRIDGE == 1)) && { [[ -x $BIN/robot_bridge/grtc-bridge ]] || bad "$BIN/robot_bridge/grtc-bridge is missing"; }
((ROBOT_SIM == 1)) && { [[ -x $BIN/robot_bridge/grtc-robot-sim ]] || bad "$BIN/robot_bridge/grtc-robot-sim is missing"; }
((CONSOLE == 1)) && { [[ -x $BIN/operator_console/grtc-console ]] || bad "$BIN/operator_console/grtc-console is missing"; }
lab_check_tools || exit 5

RUN_DIR=${RUN_DIR:-runs/lab-$(date -u +%Y%m%d-%H%M%S)}
mkdir -p "$RUN_DIR" || bad "--run-dir $RUN_DIR: cannot create"
RUN_DIR=$(cd "$RUN_DIR" && pwd)
SEED=${SEED:-$(od -An -N4 -tu4 /dev/urandom | tr -d ' ')}
if [[ -z $KEY ]]; then
  KEY=$RUN_DIR/lab.key
  "$BIN"/messaging/grtc-keygen --force "$KEY" >/dev/null || exit 2
fi
[[ -r $KEY ]] || bad "lab key $KEY: cannot read"
export GRTC_KEY_FILE=$KEY
GROUP=239.255.76.91
export LCM_DEFAULT_URL="udpm://$GROUP:$PORT?ttl=1"

LAB_PIDS=()
finish() {  # the one way out: everything of the lab goes, the logs stay
  local status=$1
  trap '' INT TERM
  trap - EXIT
  lab_down
  echo "lab.sh: lab $ID removed; logs in $RUN_DIR (relay: relay.log, drops: loss_counts.txt)" >&2
  exit "$status"
}
trap 'echo "lab.sh: stopping" >&2; finish 130' INT TERM
trap 'finish $?' EXIT
# Unique per run: parallel labs (tests) never share a namespace.
ID="l$$$(od -An -N2 -tx2 /dev/urandom | tr -d ' ')"
lab_up "$ID" "$RUN_DIR" "$HOSTS" "$GROUP" "$PORT" || exit 5
if [[ $IMPAIR == netem && $LAB_NETEM == 0 ]]; then
  echo "lab.sh: --impair-with netem: this kernel has no netem qdisc (use relay or auto)" >&2
  exit 5
fi
[[ $IMPAIR == relay ]] && LAB_NETEM=0
echo "LAB_NETEM=$LAB_NETEM" >>"$RUN_DIR/lab.env"
echo "SEED=$SEED" >>"$RUN_DIR/lab.env"
for h in $HOSTS; do
  # shellcheck disable=SC2086  # five figures
  lab_set_link "$h" ${LINK[$h]} || exit 5
done
lab_start_relay "$BIN" "$SEED"
MECH="nftables loss + grtc-impair-relay (seed $SEED)"
((LAB_NETEM == 1)) && MECH="netem (relay forwarding only)"
echo "lab.sh: lab $ID: hosts $HOSTS on $LCM_DEFAULT_URL; impairments by $MECH:" >&2
cat "$RUN_DIR"/links/*.desc | sed 's/^/lab.sh:   /' >&2

EXECUTOR=(--executor sim)
((BRIDGE == 1)) && EXECUTOR=(--executor bridge)
lab_run sim "$RUN_DIR/sim.log" "$BIN"/simulator/grtc-sim --scene "$SCENE" --state-file "$RUN_DIR/sim_state.json" "${EXECUTOR[@]}"
for ((i = 1; i <= WORKERS; i++)); do
  lab_run "worker-$i" "$RUN_DIR/worker-$i.log" "$BIN"/planner/grtc-worker --id "worker-$i"
done
if ((BRIDGE == 1)); then
  # shellcheck disable=SC2086  # the flags are a word list on purpose
  lab_run robot "$RUN_DIR/bridge.log" "$BIN"/robot_bridge/grtc-bridge $BRIDGE_FLAGS
fi
if ((ROBOT_SIM == 1)); then
  # shellcheck disable=SC2086
  lab_run robot "$RUN_DIR/robot_sim.log" "$BIN"/robot_bridge/grtc-robot-sim --scene "$SCENE" $ROBOT_SIM_FLAGS
fi
{
  echo "LAB_PIDS=\"${LAB_PIDS[*]}\""
} >>"$RUN_DIR/lab.env"

status=0
COORD=(ip netns exec "$(lab_ns console)" "$BIN"/planner/grtc-coordinator --source "$SOURCE" --min-workers "$WORKERS"
  --log-dir "$RUN_DIR" "${EXECUTOR[@]}" "${EXTRA[@]}")
if ((CONSOLE == 1)); then
  "${COORD[@]}" >"$RUN_DIR/coordinator.out" 2>"$RUN_DIR/coordinator.log" &
  COORD_PID=$!
  LAB_PIDS=("$COORD_PID" "${LAB_PIDS[@]}")
  ip netns exec "$(lab_ns console)" "$BIN"/operator_console/grtc-console --log-file "$RUN_DIR/console.log" || true
  kill -TERM "$COORD_PID" 2>/dev/null
  wait "$COORD_PID" || status=$?
  cat "$RUN_DIR/coordinator.out"
else
  echo "lab.sh: session on the console host (log $RUN_DIR/coordinator.log)" >&2
  "${COORD[@]}" 2>"$RUN_DIR/coordinator.log" &
  COORD_PID=$!
  # The coordinator goes first on Ctrl-C: it cancels its requests and logs the end.
  LAB_PIDS=("$COORD_PID" "${LAB_PIDS[@]}")
  wait "$COORD_PID" || status=$?
fi
echo "lab.sh: the coordinator exited with $status" >&2
if ((HOLD == 1)); then
  echo "lab.sh: --hold: the lab stays up until Ctrl-C (lab.sh cut|restore $RUN_DIR HOST)" >&2
  while true; do sleep 1; done
fi
exit $status
