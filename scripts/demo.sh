#!/usr/bin/env bash
# The main job, end to end on a fresh machine: set up, then plan a reach with
# KPIECE on a bundled cluttered scene, verify the plan by re-simulation, and
# draw the start state and the plan.
#   scripts/demo.sh [--scene FILE] [--seed N] [--time-limit S] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
SCENE=scenes/bench/scene_03.xml
SEED=1
TIME_LIMIT=60
OUT=demo-output
while (($#)); do
  case "$1" in
    --scene) SCENE=$2; shift 2 ;;
    --seed) SEED=$2; shift 2 ;;
    --time-limit) TIME_LIMIT=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    *) echo "demo.sh: unknown option '$1' (--scene, --seed, --time-limit, --out)" >&2; exit 2 ;;
  esac
done
scripts/setup.sh
BIN=${GRTC_BUILD_DIR:-build}
mkdir -p "$OUT"

echo "== scene $SCENE: start state -> $OUT/start.png"
"$BIN"/simulator/grtc-scene render "$SCENE" --out "$OUT/start.png"

echo "== planning with KPIECE (seed $SEED, budget ${TIME_LIMIT} s)"
status=0
"$BIN"/planner/grtc-plan --scene "$SCENE" --planner kpiece --seed "$SEED" \
  --time-limit "$TIME_LIMIT" --plan-out "$OUT/plan.json" || status=$?
if [[ $status -eq 0 ]]; then
  "$BIN"/simulator/grtc-scene render "$SCENE" --plan "$OUT/plan.json" --view shelf --out "$OUT/plan.png"
  echo "== plan: $OUT/plan.json, picture: $OUT/plan.png"
fi

# Guided-RTC: the straight-line heuristic proposes pushes, then the reach.
GUIDED_SCENE=scenes/bench/scene_02.xml
echo "== Guided-RTC with the straight-line heuristic on $GUIDED_SCENE (T_overall 60 s, T_pushing 10 s)"
guided=0
"$BIN"/planner/grtc-guide --scene "$GUIDED_SCENE" --source heuristic --seed "$SEED" --time-limit 60 \
  --push-time-limit 10 --plan-out "$OUT/guided_plan.json" --actions-out "$OUT/guided_actions.jsonl" || guided=$?
if [[ -s "$OUT/guided_plan.json" ]]; then
  "$BIN"/simulator/grtc-scene render "$GUIDED_SCENE" --plan "$OUT/guided_plan.json" --view shelf \
    --out "$OUT/guided_plan.png" >/dev/null
  echo "== guided plan: $OUT/guided_plan.json, picture: $OUT/guided_plan.png, actions: $OUT/guided_actions.jsonl"
fi
((status == 0)) && status=$guided
exit $status
