#!/usr/bin/env bash
# grtc-viewer under a virtual X server (Xvfb) against a real short session:
# grtc-sim and two workers on scene_02, the coordinator with scripted guidance.
# The viewer writes a picture of every state it shows: the start state is not
# blank and the end state differs from it. A second viewer takes one
# screenshot and exits by itself; without a display the viewer says so in one
# line and exits 2.
#   viewer_xvfb_test.sh BUILD_DIR SOURCE_DIR PORT
set -uo pipefail
BUILD=$1 SRC=$2 PORT=$3
export LCM_DEFAULT_URL="udpm://239.255.76.91:$PORT?ttl=0"
VIEWER=$BUILD/simulator/viewer/grtc-viewer
PROBE=$BUILD/tests/png_probe
WORK=$(mktemp -d "${TMPDIR:-/tmp}/grtc-viewer-XXXXXX")
PIDS=()
cleanup() {
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null; done
  rm -rf "$WORK"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$WORK"/*.log; do echo "--- $f" >&2; tail -n 20 "$f" >&2; done
  exit 1
}
waitfor() {  # seconds, description, command...: polls every 0.2 s
  local deadline=$((SECONDS + $1)) what=$2
  shift 2
  until "$@"; do
    ((SECONDS < deadline)) || fail "timed out waiting for $what"
    sleep 0.2
  done
}
"$SRC"/scripts/multicast_route.sh || fail "no multicast route"
command -v Xvfb >/dev/null || fail "no Xvfb (Debian package xvfb)"

# No display at all: one line, exit 2.
env -u DISPLAY -u WAYLAND_DISPLAY "$VIEWER" >/dev/null 2>"$WORK/nodisplay.err"
code=$?
[[ $code -eq 2 ]] || fail "without a display: exit $code, expected 2 ($(cat "$WORK/nodisplay.err"))"
[[ $(grep -vc '^\[' "$WORK/nodisplay.err") -eq 1 ]] && grep -q '^grtc-viewer: no display for the viewer window' "$WORK/nodisplay.err" ||
  fail "without a display: expected one line 'no display for the viewer window', got: $(cat "$WORK/nodisplay.err")"

# Xvfb picks a free display number and writes it to fd 3.
Xvfb -displayfd 3 -screen 0 1024x768x24 -nolisten tcp 3>"$WORK/display" 2>"$WORK/xvfb.log" &
PIDS+=($!)
waitfor 20 "Xvfb" test -s "$WORK/display"
export DISPLAY=":$(head -n 1 "$WORK/display")"

"$BUILD"/simulator/grtc-sim --scene "$SRC/scenes/bench/scene_02.xml" 2>"$WORK/sim.log" &
PIDS+=($!)
for i in 1 2; do
  "$BUILD"/planner/grtc-worker 2>"$WORK/worker-$i.log" &
  PIDS+=($!)
done
mkdir -p "$WORK/shots"
"$VIEWER" --width 640 --height 480 --no-shadows --screenshot-dir "$WORK/shots" 2>"$WORK/viewer.log" &
VIEWER_PID=$!
PIDS+=("$VIEWER_PID")
waitfor 60 "the viewer's picture of the start state" test -s "$WORK/shots/state_1.png"

"$BUILD"/planner/grtc-coordinator --source "scripted:$SRC/scenes/guidance/scene_02.jsonl" --min-workers 2 \
  --time-limit 60 --push-time-limit 10 --session-id viewer-test --json >"$WORK/result.json" 2>"$WORK/coordinator.log" ||
  fail "coordinator exit $?"
grep -q '"success":true' "$WORK/result.json" || fail "session did not succeed: $(cat "$WORK/result.json")"
shots() { ls "$WORK/shots" | sed -n 's/^state_\([0-9]*\)\.png$/\1/p' | sort -n; }
later_state() { [[ $(shots | tail -n 1) -gt 1 ]]; }
waitfor 30 "a picture of a state after the start" later_state
last=$(shots | tail -n 1)

kill -TERM "$VIEWER_PID"
wait "$VIEWER_PID"
code=$?
[[ $code -eq 0 ]] || fail "viewer stopped by SIGTERM: exit $code"

read -r w h var < <("$PROBE" stats "$WORK/shots/state_1.png") || fail "unreadable picture"
[[ $w == 640 && $h == 480 ]] || fail "the window's picture is ${w}x$h, expected 640x480"
awk -v v="$var" 'BEGIN { exit !(v > 500) }' || fail "the start state's picture looks blank (variance $var)"
share=$("$PROBE" differ "$WORK/shots/state_1.png" "$WORK/shots/state_$last.png")
awk -v s="$share" 'BEGIN { exit !(s > 0.005) }' ||
  fail "state $last looks like the start state ($share of the pixels differ): the viewer did not follow"

# One screenshot after 2 frames, then the viewer ends by itself.
timeout 60 "$VIEWER" --width 320 --height 240 --screenshot "$WORK/one.png" --frames 2 2>"$WORK/viewer-one.log" ||
  fail "grtc-viewer --screenshot: exit $?"
read -r w h var < <("$PROBE" stats "$WORK/one.png") || fail "unreadable screenshot"
[[ $w == 320 && $h == 240 ]] || fail "--screenshot picture is ${w}x$h, expected 320x240"
echo "viewer_xvfb: ok (states 1..$last shown, $share of the pixels changed)"
