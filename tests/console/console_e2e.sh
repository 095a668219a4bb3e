#!/usr/bin/env bash
# The real console in tmux (80x24) against a real system: grtc-sim on
# scenes/bench/scene_02.xml, 2 grtc-worker, grtc-coordinator --source console,
# on a udpm bus of its own port.
#   console_e2e.sh BUILD_DIR SOURCE_DIR PORT
# Checks: every object id of the scene is on screen; the robot line says
# there is no bridge; [ and ] resize the target disc; the push of
# scenes/guidance/scene_02.jsonl typed as ':push obj_2 1.487 -0.148' and a
# reach ('r') make the session succeed (the coordinator exits 0).
set -uo pipefail
BUILD=$1 SRC=$2 PORT=$3
export LCM_DEFAULT_URL="udpm://239.255.76.91:$PORT?ttl=0"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/grtc-console-e2e-XXXXXX")
TMUX_SOCK="grtc-console-e2e-$$"
PIDS=()
cleanup() {
  tmux -L "$TMUX_SOCK" kill-server 2>/dev/null
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null; done
}
trap cleanup EXIT
screen() { tmux -L "$TMUX_SOCK" capture-pane -p -t console; }
fail() {
  echo "FAIL (console e2e): $*" >&2
  echo "--- screen" >&2; screen >&2
  for f in "$WORK"/*.log; do echo "--- $f" >&2; tail -n 30 "$f" >&2; done
  exit 1
}
command -v tmux >/dev/null || { echo "tmux is not installed"; exit 1; }
"$SRC"/scripts/multicast_route.sh || fail "no multicast route"

"$BUILD"/simulator/grtc-sim --scene "$SRC/scenes/bench/scene_02.xml" 2>"$WORK/sim.log" &
PIDS+=($!)
for i in 1 2; do
  "$BUILD"/planner/grtc-worker 2>"$WORK/worker-$i.log" &
  PIDS+=($!)
done
"$BUILD"/planner/grtc-coordinator --source console --min-workers 2 --time-limit 60 --push-time-limit 10 \
  --log-dir "$WORK" --session-id test-console --json >"$WORK/result.json" 2>"$WORK/coordinator.log" &
COORD=$!
PIDS+=("$COORD")

tmux -L "$TMUX_SOCK" new-session -d -s console -x 80 -y 24 \
  "LCM_DEFAULT_URL='$LCM_DEFAULT_URL' '$BUILD/operator_console/grtc-console' --session-id test-console --log-file '$WORK/console.log'; sleep 30"

# waitfor SECONDS WHAT CMD...: CMD succeeds within SECONDS (polled every 0.1 s), else fail WHAT.
waitfor() {
  local seconds=$1 what=$2
  shift 2
  for ((t = 0; t < seconds * 10; t++)); do "$@" && return 0; sleep 0.1; done
  fail "$what"
}
shows() { screen | grep -q -- "$1"; }
map_shows() { screen | head -n 17 | grep -q -- "$1"; }  # above the 7 status lines
await() { waitfor 5 "$2" shows "$1"; }  # await PATTERN WHAT: the screen shows PATTERN within 5 s

# The map: every object's id (obj_N -> N, the goal G0) on screen.
waitfor 20 "the console never showed the session waiting for guidance" shows "session test-console  guidance"
# The scene may come after the status: a console started after the server's
# first scene waits for its re-publication (every 2 s).
waitfor 10 "the map never showed the goal (no scene or world state)" map_shows "G0"
map=$(screen | head -n 17)  # above the 7 status lines
for n in $(grep -o '<body name="obj_[0-9]*"' "$SRC/scenes/bench/scene_02.xml" | grep -o '[0-9]*'); do
  grep -q "$n" <<<"$map" || fail "object $n is not on the map"
done
grep -q "G0" <<<"$map" || fail "the goal is not marked"
# No grtc-bridge on this bus: the robot line says so.
screen | grep -q "^robot: no bridge" || fail "the robot line does not say 'robot: no bridge'"

keys() { tmux -L "$TMUX_SOCK" send-keys -t console "$@"; }
# The cursor's world coordinates on the input line ("cursor (x, y)").
cursor() { screen | sed -n 's/^cursor (\([-0-9.]*\), \([-0-9.]*\)).*/\1 \2/p'; }
read -r x0 y0 <<<"$(cursor)"
[[ -n $x0 ]] || fail "no cursor coordinates on the input line"
# Real key sequences through the terminal: an arrow is a 1 cm step, Shift+arrow 5 cm.
keys Right Right Up
await "^cursor ($(awk -v x="$x0" 'BEGIN { printf "%.3f", x + 0.02 }'), $(awk -v y="$y0" 'BEGIN { printf "%.3f", y + 0.01 }'))" \
  "arrows did not move the cursor by 1 cm steps: $(cursor)"
keys S-Left S-Down
await "^cursor ($(awk -v x="$x0" 'BEGIN { printf "%.3f", x - 0.03 }'), $(awk -v y="$y0" 'BEGIN { printf "%.3f", y - 0.04 }'))" \
  "Shift+arrows did not move the cursor by 5 cm steps: $(cursor)"
# A mouse click on obj_2's label (an xterm X10 mouse report: ESC [ M, button,
# column and row, each + 32, 1-based) selects it: the input line offers its target.
pos=$(screen | head -n 17 | awk '{ i = index($0, " 2 "); if (i) { print i, NR; exit } }')
[[ -n $pos ]] || fail "obj_2's label not found on the map"
read -r col row <<<"$pos"
hex() { printf '%02x' "$1"; }
tmux -L "$TMUX_SOCK" send-keys -t console -H 1b 5b 4d 20 "$(hex $((col + 1 + 32)))" "$(hex $((row + 32)))"
tmux -L "$TMUX_SOCK" send-keys -t console -H 1b 5b 4d 23 "$(hex $((col + 1 + 32)))" "$(hex $((row + 32)))"
await "^obj_2 -> " "a click on obj_2's label did not select it: $(screen | tail -n 1)"
keys Escape
await "^cursor (" "Esc did not leave the target mode"
# '[' and ']' resize the target disc by 1 cm, shown on the input line; back to 0.10 m.
keys -l ']]['
await "^cursor ([-0-9.]*, [-0-9.]*) disc r 0.11 m" "] ] [ did not make the disc 0.11 m: $(screen | tail -n 1)"
keys -l '['
await "^cursor ([-0-9.]*, [-0-9.]*) disc r 0.10 m" "[ did not shrink the disc back: $(screen | tail -n 1)"
# The first action of scenes/guidance/scene_02.jsonl, typed; it carries the disc's radius.
keys ':push obj_2 1.487 -0.148' Enter
await "sent action 1: push obj_2 to (1.487, -0.148) within 0.10 m" "the push was not sent"
# Wait for the next guidance (action 1), then reach; a coordinator that ended stops the wait.
asks_again_or_ended() { shows "guidance  (console)  action 1" || ! kill -0 "$COORD" 2>/dev/null; }
waitfor 60 "the session did not ask for the second action" asks_again_or_ended
shows "guidance  (console)  action 1" || fail "the session did not ask for the second action"
# What the push changed: where obj_2 ended against its target (once the
# state after its execution has arrived).
await "^changed: obj_2: ended [0-9.]* m from its target" "no report of what the push changed: $(screen | tail -n 4)"
keys r
wait "$COORD"
status=$?
[[ $status -eq 0 ]] || fail "coordinator exit $status"
grep -q '"success":true' "$WORK/result.json" || fail "session did not succeed: $(cat "$WORK/result.json")"
sleep 1
screen | grep -q "succeeded" || fail "the console did not show the session's success"
keys q
sleep 0.5
tmux -L "$TMUX_SOCK" list-panes -t console -F '#{pane_current_command}' 2>/dev/null | grep -q grtc-console &&
  fail "q did not quit the console"
rm -rf "$WORK"
echo "ok (console e2e)"
