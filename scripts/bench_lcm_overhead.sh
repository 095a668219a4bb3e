#!/usr/bin/env bash
# Messaging overhead of the LCM system against the in-process planning core:
# the same Guided-RTC sessions (heuristic source, same seeds, quick profile
# budgets: T_overall 60 s, T_pushing 10 s) run by grtc-guide in one process and
# by grtc-sim + one grtc-worker + grtc-coordinator over udpm, one after the
# other on the same machine. With one worker and --race 1 both plan the same
# subproblems with the same seeds, so the time difference is the system's.
#   scripts/bench_lcm_overhead.sh [--seeds N] [--scenes "FILES"] [--port P]
# Prints one line per session and the totals (for BENCHMARKS.md).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${GRTC_BUILD_DIR:-build}
SEEDS=3
SCENES=$(ls scenes/bench/scene_*.xml)
PORT=7750
while (($#)); do
  case "$1" in
    --seeds) SEEDS=$2; shift 2 ;;
    --scenes) SCENES=$2; shift 2 ;;
    --port) PORT=$2; shift 2 ;;
    *) echo "bench_lcm_overhead.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
export LCM_DEFAULT_URL="udpm://239.255.76.91:$PORT?ttl=0"
scripts/multicast_route.sh
WORK=$(mktemp -d)
num() { sed -E "s/.*\"$1\":([-0-9.e+]+|true|false).*/\1/" "$2"; }

printf "%-28s %4s %10s %8s %10s %8s %7s\n" scene seed inproc_s ok lcm_s ok ratio
total_in=0 total_lcm=0 same=0 n=0
ratios=()
for scene in $SCENES; do
  for ((seed = 1; seed <= SEEDS; seed++)); do
    "$BIN"/planner/grtc-guide --scene "$scene" --source heuristic --seed "$seed" --time-limit 60 \
      --push-time-limit 10 --json >"$WORK/in.json" 2>/dev/null || true
    "$BIN"/simulator/grtc-sim --scene "$scene" 2>"$WORK/sim.log" &
    sim=$!
    "$BIN"/planner/grtc-worker 2>"$WORK/worker.log" &
    worker=$!
    "$BIN"/planner/grtc-coordinator --source heuristic --seed "$seed" --time-limit 60 --push-time-limit 10 \
      --log-dir "$WORK" --json >"$WORK/lcm.json" 2>"$WORK/coord.log" || true
    kill -TERM "$sim" "$worker"; wait "$sim" "$worker" 2>/dev/null || true
    t_in=$(num planning_time_s "$WORK/in.json") ok_in=$(num success "$WORK/in.json")
    t_lcm=$(num planning_time_s "$WORK/lcm.json") ok_lcm=$(num success "$WORK/lcm.json")
    ratio=$(awk -v a="$t_lcm" -v b="$t_in" 'BEGIN { printf "%.3f", a / b }')
    printf "%-28s %4d %10.2f %8s %10.2f %8s %7s\n" "$(basename "$scene")" "$seed" "$t_in" "$ok_in" "$t_lcm" "$ok_lcm" "$ratio"
    total_in=$(awk -v a="$total_in" -v b="$t_in" 'BEGIN { print a + b }')
    total_lcm=$(awk -v a="$total_lcm" -v b="$t_lcm" 'BEGIN { print a + b }')
    [[ $ok_in == "$ok_lcm" ]] && same=$((same + 1))
    n=$((n + 1))
    ratios+=("$ratio")
  done
done
median=$(printf "%s\n" "${ratios[@]}" | sort -g | awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }')
echo "sessions: $n, same outcome: $same"
awk -v a="$total_lcm" -v b="$total_in" -v m="$median" \
  'BEGIN { printf "total time: in-process %.1f s, LCM system %.1f s, ratio %.3f; median per-session ratio %.3f\n", b, a, a / b, m }'
rm -rf "$WORK"
