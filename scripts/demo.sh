#!/usr/bin/env bash
# The main job, end to end on a fresh machine: set up, then run one Guided-RTC
# session through the distributed system (grtc-sim, one grtc-worker per core,
# grtc-coordinator over LCM) with the straight-line heuristic proposing the
# actions on a bundled cluttered scene; print its progress and result, draw the
# executed plan, and re-plan every request of the session log to show it is
# reproducible.
#   scripts/demo.sh [--scene FILE] [--seed N] [--time-limit S] [--workers N] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
SCENE=scenes/bench/scene_05.xml
SEED=1
TIME_LIMIT=60
WORKERS=$(nproc)
OUT=demo-output
while (($#)); do
  case "$1" in
    --scene) SCENE=$2; shift 2 ;;
    --seed) SEED=$2; shift 2 ;;
    --time-limit) TIME_LIMIT=$2; shift 2 ;;
    --workers) WORKERS=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    *) echo "demo.sh: unknown option '$1' (--scene, --seed, --time-limit, --workers, --out)" >&2; exit 2 ;;
  esac
done
scripts/setup.sh
BIN=${GRTC_BUILD_DIR:-build}
mkdir -p "$OUT"

echo "== scene $SCENE: start state -> $OUT/start.png"
"$BIN"/simulator/grtc-scene render "$SCENE" --out "$OUT/start.png"

echo "== Guided-RTC session over LCM: grtc-sim, $WORKERS worker(s), coordinator with the heuristic" \
  "(seed $SEED, T_overall ${TIME_LIMIT} s, T_pushing 10 s); logs in $OUT/run"
rm -rf "$OUT/run"
status=0
scripts/launch.sh --scene "$SCENE" --workers "$WORKERS" --source heuristic --run-dir "$OUT/run" -- \
  --seed "$SEED" --time-limit "$TIME_LIMIT" --push-time-limit 10 --plan-out "$OUT/plan.json" || status=$?

if [[ -s "$OUT/plan.json" ]]; then
  "$BIN"/simulator/grtc-scene render "$SCENE" --plan "$OUT/plan.json" --view shelf --out "$OUT/plan.png" >/dev/null
  echo "== executed plan: $OUT/plan.json, picture: $OUT/plan.png"
fi
LOG=$(ls "$OUT"/run/*.lcmlog 2>/dev/null | head -n 1 || true)
if [[ -n $LOG ]]; then
  echo "== session log $LOG: re-planning every request from its recorded seed and start state"
  "$BIN"/planner/grtc-replay "$LOG" --replan || status=$?
fi
exit $status
