#!/usr/bin/env bash
# grtc_msgs.jar (the types lcm-spy loads, scripts/spy.sh) reads what the C++
# processes send: GrtcLogCheck decodes every GRTC event through the jar's
# classes and encodes it again byte for byte (tests/tools/java/GrtcLogCheck.java).
#   spy_types_test.sh BUILD_DIR SOURCE_DIR PORT JAR LCM_JAR CHECK_CLASSES
# 1. session: a real scripted session (grtc-sim, 2 workers, coordinator on a udpm
#    bus of the test's port, unsigned): every message of its log decodes; the
#    types it never sends are reported missing (exit 1, and nothing else fails).
# 2. every type: that log and one message of every type signed with a lab key
#    (spy_sample_log; the 40-byte tag after each encoding): all decode, each
#    type at least once signed.
# 3. refused: a scene_t cut short by 4 bytes fails the check, naming the channel.
# Exit 77 (skipped) when the build found no JDK or lcm.jar (JAR empty).
set -uo pipefail
BUILD=$1 SRC=$2 PORT=$3 JAR=$4 LCM_JAR=$5 CLASSES=$6
if [[ -z $JAR ]]; then
  echo "skipped: grtc_msgs.jar not built (no JDK or lcm.jar at configure time: default-jdk-headless, liblcm-java)"
  exit 77
fi
export LCM_DEFAULT_URL="udpm://239.255.76.91:$PORT?ttl=0"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/grtc-spy-types-XXXXXX")
PIDS=()
cleanup() {
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null; done
  PIDS=()
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$WORK"/*.log "$WORK"/*.out; do [[ -f $f ]] && { echo "--- $f" >&2; tail -n 30 "$f" >&2; }; done
  exit 1
}
check() {  # output name, logs...
  local name=$1
  shift
  java -cp "$JAR:$LCM_JAR:$CLASSES" GrtcLogCheck "$SRC/lcmtypes/README.md" "$@" >"$WORK/$name.out" 2>"$WORK/$name.err"
}
# The types on the channels: every .lcm file but header_t (only ever nested).
TYPES=$(cd "$SRC/lcmtypes" && ls ./*.lcm | sed 's|^\./||; s|\.lcm$||' | grep -vx header_t | sort)
NTYPES=$(wc -l <<<"$TYPES")
"$SRC"/scripts/multicast_route.sh || fail "no multicast route"

# ---- 1. a real session's log ----
"$BUILD"/simulator/grtc-sim --scene "$SRC/scenes/bench/scene_02.xml" 2>"$WORK/sim.log" &
PIDS+=($!)
for i in 1 2; do
  "$BUILD"/planner/grtc-worker 2>"$WORK/worker-$i.log" &
  PIDS+=($!)
done
"$BUILD"/planner/grtc-coordinator --source "scripted:$SRC/scenes/guidance/scene_02.jsonl" --min-workers 2 \
  --time-limit 60 --push-time-limit 10 --log-dir "$WORK" --session-id spy-types --json \
  >"$WORK/result.out" 2>"$WORK/coordinator.log" || fail "session: coordinator exit $?"
cleanup
SESSION=$WORK/spy-types.lcmlog
[[ -s $SESSION ]] || fail "session: no log $SESSION"
check session "$SESSION"
status=$?
cat "$WORK/session.out"
[[ $status -eq 1 ]] || fail "session: GrtcLogCheck exit $status, expected 1 (types a session never sends): $(cat "$WORK/session.err")"
# Every failure is a missing type: every message of the session decoded.
others=$(grep -v -e "no message of type" -e "check(s) failed" "$WORK/session.err")
[[ -z $others ]] || fail "session: messages of a real session failed: $others"
decoded=$(grep -c "^grtc_msgs\." "$WORK/session.out")
[[ $decoded -ge 8 ]] || fail "session: only $decoded types in a scripted session's log"
echo "session: $decoded types decoded; missing (never sent by a scripted session):" \
  "$(sed -n 's/.*no message of type \([a-z0-9_]*\).*/\1/p' "$WORK/session.err" | tr '\n' ' ')"

# ---- 2. every type, signed ----
"$BUILD"/messaging/grtc-keygen "$WORK/lab.key" >/dev/null || fail "grtc-keygen failed"
"$BUILD"/tests/spy_sample_log "$WORK/samples.lcmlog" --key "$WORK/lab.key" >"$WORK/samples-writer.out" 2>"$WORK/samples-writer.log" ||
  fail "spy_sample_log exit $?"
check all "$SESSION" "$WORK/samples.lcmlog" || fail "every type: GrtcLogCheck exit $?: $(cat "$WORK/all.err")"
cat "$WORK/all.out"
got=$(sed -n 's/^grtc_msgs\.\([a-z0-9_]*\):.*/\1/p' "$WORK/all.out" | sort)
[[ $got == "$TYPES" ]] || fail "every type: decoded types differ from lcmtypes/*.lcm: $(diff <(echo "$TYPES") <(echo "$got") | tr '\n' ' ')"
grep -q "(0 signed)" "$WORK/all.out" && fail "every type: a type never decoded with its lab-key tag: $(grep "(0 signed)" "$WORK/all.out")"
echo "every type: $NTYPES types decoded, each at least once with its lab-key tag"

# ---- 3. a truncated message is refused ----
"$BUILD"/tests/spy_sample_log "$WORK/cut.lcmlog" --truncate GRTC_SCENE >/dev/null 2>"$WORK/cut-writer.log" ||
  fail "spy_sample_log --truncate exit $?"
check cut "$WORK/cut.lcmlog"
status=$?
[[ $status -eq 1 ]] || fail "truncated: GrtcLogCheck exit $status, expected 1"
line=$(grep -m1 "on GRTC_SCENE: scene_t does not decode" "$WORK/cut.err") ||
  fail "truncated: no decode error named GRTC_SCENE: $(cat "$WORK/cut.err")"
[[ $(grep -c "does not decode" "$WORK/cut.err") -eq 1 ]] || fail "truncated: more than the cut message failed: $(cat "$WORK/cut.err")"
echo "truncated: refused: $line"
rm -rf "$WORK"
echo "ok"
