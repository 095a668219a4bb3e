#!/usr/bin/env bash
# Racing: the time to the first exact, verified solution of the push
# subproblem of one high-level action, planned by RRT (sampling only, no
# straight paths) on one worker against two workers racing different seeds
# (grtc-coordinator --race 2). Both settings run on the same system (sim + 2
# workers), seed by seed, one after the other. The action is the first of the
# recorded guidance for scenes/bench/scene_02.xml; its approach is sampled too
# (and raced), so each seed pushes from the approach state its approach found;
# a session whose approach failed has no push and is left out of the medians.
# The session stops after the push: no reach, and no reach probe or reach
# beside the actions (--reach-probe 0), which would take the second worker's core.
# Push planning stops after 5 s whatever T_pushing is (GuidedConfig::push_limit_s),
# while an unsolved push counts as --push-time-limit in the medians: keep it at 5
# (the default) so that the censoring value is the time actually planned.
#   scripts/bench_racing.sh [--seeds N] [--push-time-limit S] [--port P]
# Prints one line per seed and the medians (for BENCHMARKS.md).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${GRTC_BUILD_DIR:-build}
SEEDS=15
PUSH_LIMIT=5
PORT=7751
SCENE=scenes/bench/scene_02.xml
while (($#)); do
  case "$1" in
    --seeds) SEEDS=$2; shift 2 ;;
    --push-time-limit) PUSH_LIMIT=$2; shift 2 ;;
    --port) PORT=$2; shift 2 ;;
    *) echo "bench_racing.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
export LCM_DEFAULT_URL="udpm://239.255.76.91:$PORT?ttl=0"
scripts/multicast_route.sh
WORK=$(mktemp -d)
grep -m1 '"push"' scenes/guidance/scene_02.jsonl >"$WORK/push.jsonl"
field() { sed -E "s/.*\"$1\":([-0-9.e+]+|true|false).*/\1/" <<<"$2"; }

run_session() {  # race seed -> "approach_s push_s ok failed_phase"
  "$BIN"/simulator/grtc-sim --scene "$SCENE" 2>/dev/null &
  local sim=$!
  "$BIN"/planner/grtc-worker 2>/dev/null &
  local w1=$!
  "$BIN"/planner/grtc-worker 2>/dev/null &
  local w2=$!
  local out
  out=$("$BIN"/planner/grtc-coordinator --source "scripted:$WORK/push.jsonl" --planner rrt --no-direct \
    --race "$1" --seed "$2" --min-workers 2 --reach-probe 0 --time-limit 120 --push-time-limit "$PUSH_LIMIT" \
    --log-dir "$WORK" --json 2>/dev/null || true)
  kill -TERM "$sim" "$w1" "$w2"; wait "$sim" "$w1" "$w2" 2>/dev/null || true
  # The first (only) action: push_s is the time to the push's accepted plan.
  local action=${out#*\"actions\":[}
  action=${action%%\}*}
  local phase=${action#*\"failed_phase\":\"}
  phase=${phase%%\"*}
  echo "$(field approach_s "$action") $(field push_s "$action") $(field success "$action") ${phase:-none}"
}

printf "%4s %10s %10s %6s %10s %10s %6s\n" seed 1:approach 1:push ok 2:approach 2:push ok
one=() two=()
for ((seed = 1; seed <= SEEDS; seed++)); do
  read -r a1 t1 ok1 ph1 <<<"$(run_session 1 "$seed")"
  read -r a2 t2 ok2 ph2 <<<"$(run_session 2 "$seed")"
  printf "%4d %10.2f %10.2f %6s %10.2f %10.2f %6s\n" "$seed" "$a1" "$t1" "${ok1}/$ph1" "$a2" "$t2" "${ok2}/$ph2"
  # A push not solved in time counts as the whole budget (a lower bound).
  if [[ $ph1 != approach ]]; then [[ $ok1 == true ]] || t1=$PUSH_LIMIT; one+=("$t1"); fi
  if [[ $ph2 != approach ]]; then [[ $ok2 == true ]] || t2=$PUSH_LIMIT; two+=("$t2"); fi
done
median() { printf "%s\n" "$@" | sort -g | awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }
m1=$(median "${one[@]}") m2=$(median "${two[@]}")
awk -v a="$m1" -v b="$m2" -v n1="${#one[@]}" -v n2="${#two[@]}" 'BEGIN { printf "median time to the first exact push plan: 1 worker %.2f s (%d pushes), 2 racing %.2f s (%d pushes), ratio %.2f\n", a, n1, b, n2, b / a }'
rm -rf "$WORK"
