#!/usr/bin/env bash
# Table II in simulation: sessions executed by grtc-bridge on its perturbed
# `sim` backend (docs/bridge.md, docs/real_world.md), classified as success,
# planning failure or execution failure, per approach, closed and open loop.
#
#   scripts/bench_bridge.sh [--scenes "01 02 ..."] [--approaches "rrt kpiece grtc-heuristic guided"]
#                           [--loops "closed open"] [--perturbation strong] [--seeds N]
#                           [--time-limit 60] [--push-time-limit 10] [--workers N] [--out DIR]
#                           [--margins "CLEARANCE DEPTH LATERAL"]
#
# Every session is a fresh system of real processes on a udpm port of its own:
# grtc-sim --executor bridge, grtc-bridge --backend sim, N workers and a
# grtc-coordinator --executor bridge. Approaches:
#   rrt, kpiece      no guidance (--source none): the whole budget on one reach
#                    plan, sampling only (--no-direct), as the paper's baselines
#   grtc-heuristic   the improved straight-line heuristic (docs/heuristic.md)
#   guided           the operator's guidance of scenes/operator/scene_NN.txt
#                    through grtc-console --script (the same pushes whatever
#                    happens: a scripted operator does not adapt)
# --margins: the coordinator's --shelf-clearance, --grasp-margin and
# --grasp-lateral-margin in metres (default "0 0 0": the paper's rules);
# sessions with margins are keyed and tabled apart from those without.
# closed: the bridge stops on a 5 cm deviation and the coordinator re-plans
# from the observed state; open: plans run to the end (--open-loop on both).
# Results (one JSON line per session) go to OUT/results.jsonl; finished
# sessions are skipped when run again. OUT/table.md is the table.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${GRTC_BUILD_DIR:-build}
SCENES="01 02 03 04 05 06 07 08 09 10"
APPROACHES="rrt kpiece grtc-heuristic guided"
LOOPS="closed open"
PERTURBATION=strong
SEEDS=1
TIME_LIMIT=60
PUSH_TIME_LIMIT=10
WORKERS=$(nproc)
OUT=results/bridge
PORT_BASE=7900
MARGINS="0 0 0"
while (($#)); do
  case "$1" in
    --scenes) SCENES=$2; shift 2 ;;
    --approaches) APPROACHES=$2; shift 2 ;;
    --loops) LOOPS=$2; shift 2 ;;
    --perturbation) PERTURBATION=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --time-limit) TIME_LIMIT=$2; shift 2 ;;
    --push-time-limit) PUSH_TIME_LIMIT=$2; shift 2 ;;
    --workers) WORKERS=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --margins) MARGINS=$2; shift 2 ;;
    *) echo "bench_bridge.sh: unknown option '$1' (see the comment at the top)" >&2; exit 2 ;;
  esac
done
[[ $SEEDS =~ ^[1-9][0-9]*$ ]] || { echo "bench_bridge.sh: --seeds must be a positive integer, got '$SEEDS'" >&2; exit 2; }
[[ $WORKERS =~ ^[1-9][0-9]*$ ]] || { echo "bench_bridge.sh: --workers must be a positive integer, got '$WORKERS'" >&2; exit 2; }
read -r CLEARANCE DEPTH_MARGIN LATERAL_MARGIN EXTRA <<<"$MARGINS"
for m in "$CLEARANCE" "$DEPTH_MARGIN" "$LATERAL_MARGIN"; do
  [[ $m =~ ^[0-9]*\.?[0-9]+$ && -z ${EXTRA:-} ]] ||
    { echo "bench_bridge.sh: --margins must be three numbers in metres, got '$MARGINS'" >&2; exit 2; }
done
MARGIN_TAG=""
if [[ $MARGINS != "0 0 0" ]]; then MARGIN_TAG="/m${CLEARANCE}-${DEPTH_MARGIN}-${LATERAL_MARGIN}"; fi
for a in $APPROACHES; do
  [[ $a =~ ^(rrt|kpiece|grtc-heuristic|guided)$ ]] || { echo "bench_bridge.sh: --approaches: unknown '$a'" >&2; exit 2; }
done
for l in $LOOPS; do
  [[ $l =~ ^(closed|open)$ ]] || { echo "bench_bridge.sh: --loops: unknown '$l' (closed, open)" >&2; exit 2; }
done
for tool in simulator/grtc-sim planner/grtc-worker planner/grtc-coordinator robot_bridge/grtc-bridge operator_console/grtc-console; do
  [[ -x $BIN/$tool ]] || { echo "bench_bridge.sh: $BIN/$tool is missing: build first (scripts/setup.sh)" >&2; exit 2; }
done
mkdir -p "$OUT/runs"
RESULTS=$OUT/results.jsonl
touch "$RESULTS"
scripts/multicast_route.sh

PIDS=()
stop_all() {
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  PIDS=()
}
trap 'stop_all; echo "bench_bridge.sh: interrupted; finished sessions are in $RESULTS" >&2; exit 130' INT TERM

total=0
for s in $SCENES; do for a in $APPROACHES; do for l in $LOOPS; do for ((seed = 1; seed <= SEEDS; seed++)); do
  total=$((total + 1))
done; done; done; done
t0=$(date +%s)
n=0
for s in $SCENES; do
  scene=scenes/bench/scene_$s.xml
  [[ -r $scene ]] || { echo "bench_bridge.sh: $scene: cannot read" >&2; exit 2; }
  for a in $APPROACHES; do
    for l in $LOOPS; do
      for ((seed = 1; seed <= SEEDS; seed++)); do
        n=$((n + 1))
        key="scene_$s/$a/$l/$seed/$PERTURBATION$MARGIN_TAG"
        if grep -q "\"key\": \"$key\"" "$RESULTS"; then continue; fi
        run=$OUT/runs/$(tr / _ <<<"$key")
        rm -rf "$run"
        mkdir -p "$run"
        export LCM_DEFAULT_URL="udpm://239.255.76.91:$((PORT_BASE + n % 50))?ttl=0"
        bridge_flags=(--backend sim --perturbation "$PERTURBATION" --seed "$seed")
        coord_flags=(--executor bridge --seed "$seed" --time-limit "$TIME_LIMIT" --push-time-limit "$PUSH_TIME_LIMIT"
          --min-workers "$WORKERS" --log-dir "$run" --session-id "${key//\//-}" --json
          --shelf-clearance "$CLEARANCE" --grasp-margin "$DEPTH_MARGIN" --grasp-lateral-margin "$LATERAL_MARGIN")
        if [[ $l == open ]]; then bridge_flags+=(--open-loop); coord_flags+=(--open-loop); fi
        case $a in
          rrt | kpiece) coord_flags+=(--source none --planner "$a" --no-direct) ;;
          grtc-heuristic) coord_flags+=(--source heuristic) ;;
          guided) coord_flags+=(--source console) ;;
        esac
        "$BIN"/simulator/grtc-sim --scene "$scene" --executor bridge 2>"$run/sim.log" &
        PIDS+=($!)
        "$BIN"/robot_bridge/grtc-bridge "${bridge_flags[@]}" 2>"$run/bridge.log" &
        PIDS+=($!)
        for ((w = 1; w <= WORKERS; w++)); do
          "$BIN"/planner/grtc-worker 2>"$run/worker-$w.log" &
          PIDS+=($!)
        done
        printf '[%4ds] %d/%d %s ... ' $(($(date +%s) - t0)) "$n" "$total" "$key" >&2
        if [[ $a == guided ]]; then
          "$BIN"/operator_console/grtc-console --script "scenes/operator/scene_$s.txt" >"$run/console.out" 2>"$run/console.log" &
          PIDS+=($!)
        fi
        status=0
        "$BIN"/planner/grtc-coordinator "${coord_flags[@]}" >"$run/result.json" 2>"$run/coordinator.log" || status=$?
        stop_all
        python3 - "$run/result.json" "$key" "$s" "$a" "$l" "$seed" "$PERTURBATION" "$status" "$run/bridge.log" "$MARGINS" >>"$RESULTS" <<'EOF'
import json, re, sys
path, key, scene, approach, loop, seed, perturbation, status, bridge_log, margins = sys.argv[1:]
try:
    r = json.load(open(path))
except Exception as e:
    r = {"outcome": "error", "failure_reason": "no result: %s" % e}
stopped = 0
for line in open(bridge_log, errors="replace"):
    if ": stopped: " in line and "observed state adopted" in line:  # one line per stopped execution
        stopped += 1
print(json.dumps({"key": key, "scene": scene, "approach": approach, "loop": loop, "seed": int(seed),
                  "perturbation": perturbation, "margins": margins, "exit": int(status), "outcome": r.get("outcome"),
                  "failure_reason": r.get("failure_reason"), "time_s": r.get("planning_time_s"),
                  "failed_executions": r.get("failed_executions"), "bridge_stops": stopped}))
EOF
        tail -n 1 "$RESULTS" | python3 -c 'import json,sys; r=json.load(sys.stdin); print(r["outcome"], r["failure_reason"] or "", "%.1f s" % (r["time_s"] or 0))' >&2
      done
    done
  done
done

python3 - "$RESULTS" "$OUT/table.md" "$PERTURBATION" "$TIME_LIMIT" "$MARGINS" <<'EOF'
import json, sys, collections
results, out, perturbation, limit, margins = sys.argv[1:]
rows = [json.loads(l) for l in open(results) if l.strip()]
rows = [r for r in rows if r["perturbation"] == perturbation and r.get("margins", "0 0 0") == margins]
order = ["rrt", "kpiece", "grtc-heuristic", "guided"]
groups = collections.OrderedDict()
for a in order:
    for l in ["closed", "open"]:
        g = [r for r in rows if r["approach"] == a and r["loop"] == l]
        if g: groups[(a, l)] = g
lines = ["| approach | loop | sessions | successes | planning failures | execution failures | bridge stops (deviation etc.) | mean time of successes, s |",
         "|---|---|---|---|---|---|---|---|"]
for (a, l), g in groups.items():
    c = collections.Counter(r["outcome"] for r in g)
    ok = [r["time_s"] for r in g if r["outcome"] == "success" and r["time_s"] is not None]
    lines.append("| %s | %s | %d | %d | %d | %d | %d | %s |" % (
        a, l, len(g), c["success"], c["planning_failure"], c["execution_failure"] + c["error"],
        sum(r["bridge_stops"] for r in g), "%.1f" % (sum(ok) / len(ok)) if ok else "-"))
text = "Perturbation `%s`, T_overall %s s, margins (shelf clearance, grasp depth, grasp lateral) %s m.\n\n" % (
    perturbation, limit, margins) + "\n".join(lines) + "\n"
open(out, "w").write(text)
print(text)
EOF
