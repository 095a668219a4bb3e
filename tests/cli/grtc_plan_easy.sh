#!/usr/bin/env bash
# grtc-plan end to end on the bundled easy scene: exit 0, a JSON outcome that
# says success, and a plan file that grtc-scene can draw.
#   grtc_plan_easy.sh GRTC_PLAN GRTC_SCENE SOURCE_DIR
set -euo pipefail
PLAN=$1 SCENE_TOOL=$2 SRC=$3
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
"$PLAN" --scene "$SRC/scenes/easy.xml" --planner kpiece --seed 1 --time-limit 120 --json \
  --plan-out "$TMP/plan.json" >"$TMP/out.json"
cat "$TMP/out.json"
grep -q '"success":true' "$TMP/out.json"
grep -q '"verified":true' "$TMP/out.json"
grep -q '"format": "grtc-plan"' "$TMP/plan.json"
"$SCENE_TOOL" render "$SRC/scenes/easy.xml" --plan "$TMP/plan.json" --out "$TMP/plan.png"
test -s "$TMP/plan.png"
# Exit code 1 when there is no plan: far too little time.
set +e
"$PLAN" --scene "$SRC/scenes/bench/scene_01.xml" --time-limit 0.05 >/dev/null 2>&1
rc=$?
set -e
test "$rc" -eq 1
