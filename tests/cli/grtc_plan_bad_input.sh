#!/usr/bin/env bash
# Bad input to grtc-plan: each case must exit with code 2 and print exactly one
# line on stderr that names the problem; never a crash.
#   grtc_plan_bad_input.sh GRTC_PLAN SOURCE_DIR
set -u
PLAN=$1
SRC=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
GOOD="$SRC/scenes/easy.xml"
failures=0

# expect NAME PATTERN ARGS...: exit 2, one stderr line matching PATTERN.
expect() {
  local name=$1 pattern=$2
  shift 2
  "$PLAN" "$@" >"$TMP/out" 2>"$TMP/err"
  local rc=$?
  local lines
  lines=$(wc -l <"$TMP/err")
  if [[ $rc -ne 2 || $lines -ne 1 ]] || ! grep -q -E "$pattern" "$TMP/err"; then
    echo "FAIL $name: exit $rc, $lines stderr lines (want 2, 1 line matching '$pattern'):"
    cat "$TMP/err"
    failures=$((failures + 1))
  else
    echo "ok   $name: $(cat "$TMP/err")"
  fi
}

expect missing-scene "nope.xml.*cannot open" --scene "$TMP/nope.xml" --time-limit 1

printf '<mujoco><worldbody><body name="a"></worldbody></mujoco>\n' >"$TMP/broken.xml"
expect invalid-mjcf "broken.xml.*invalid MJCF" --scene "$TMP/broken.xml" --time-limit 1

grep -v 'name="grtc_goal"' "$GOOD" >"$TMP/no_goal.xml"
expect no-goal-marker "no_goal.xml.*no goal marker" --scene "$TMP/no_goal.xml" --time-limit 1

sed 's/data="obj_0"/data="table"/' "$GOOD" >"$TMP/goal_not_object.xml"
expect goal-not-object "goal_not_object.xml.*'table'" --scene "$TMP/goal_not_object.xml" --time-limit 1

# Put obj_1 on top of obj_0.
pos0=$(grep -o '<body name="obj_0" pos="[^"]*"' "$GOOD" | sed 's/.*pos="\([^"]*\)"/\1/')
sed "s/<body name=\"obj_1\" pos=\"[^\"]*\"/<body name=\"obj_1\" pos=\"$pos0\"/" "$GOOD" >"$TMP/overlap.xml"
expect overlapping-objects "overlap.xml.*overlap.*obj_" --scene "$TMP/overlap.xml" --time-limit 1

sed 's/<body name="obj_1" pos="[^"]*"/<body name="obj_1" pos="2.5 0 0.4782"/' "$GOOD" >"$TMP/outside.xml"
expect object-outside-shelf "outside.xml.*obj_1.*outside the shelf" --scene "$TMP/outside.xml" --time-limit 1

expect negative-time-limit "time-limit.*-1" --scene "$GOOD" --time-limit -1
expect zero-time-limit "time-limit.*'0'" --scene "$GOOD" --time-limit 0
expect non-numeric-time-limit "time-limit.*abc" --scene "$GOOD" --time-limit abc
expect unknown-planner "unknown planner 'prm'" --scene "$GOOD" --planner prm --time-limit 1

if ((failures)); then
  echo "$failures case(s) failed"
  exit 1
fi
