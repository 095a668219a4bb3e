#!/usr/bin/env bash
# Whole sessions through the LCM system with every subproblem raced on K
# workers: the quick profile (10 bench scenes x seeds 1-3, heuristic source,
# T_overall 60 s, T_pushing 10 s), one line per session, then the totals.
#   scripts/bench_race_profile.sh [--race K] [--workers N] [--seeds N] [--port P]
set -euo pipefail
cd "$(dirname "$0")/.."
RACE=2
WORKERS=2
SEEDS=3
PORT=7752
while (($#)); do
  case "$1" in
    --race) RACE=$2; shift 2 ;;
    --workers) WORKERS=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --port) PORT=$2; shift 2 ;;
    *) echo "bench_race_profile.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
export LCM_DEFAULT_URL="udpm://239.255.76.91:$PORT?ttl=0"
WORK=$(mktemp -d)
n=0 ok_n=0 total=0 total_ok=0
for scene in scenes/bench/scene_*.xml; do
  for ((seed = 1; seed <= SEEDS; seed++)); do
    out=$(scripts/launch.sh --scene "$scene" --workers "$WORKERS" --run-dir "$WORK/run" -- --seed "$seed" \
      --time-limit 60 --push-time-limit 10 --race "$RACE" --json 2>/dev/null || true)
    rm -rf "$WORK/run"
    t=$(sed -E 's/.*"planning_time_s":([0-9.e+-]+).*/\1/' <<<"$out")
    ok=$(sed -E 's/.*"success":(true|false)[,}].*/\1/' <<<"${out##*\"source\"}")
    printf "%-14s %d %8.2f %s\n" "$(basename "$scene")" "$seed" "$t" "$ok"
    n=$((n + 1))
    total=$(awk -v a="$total" -v b="$t" 'BEGIN { print a + b }')
    if [[ $ok == true ]]; then ok_n=$((ok_n + 1)); total_ok=$(awk -v a="$total_ok" -v b="$t" 'BEGIN { print a + b }'); fi
  done
done
awk -v s="$ok_n" -v n="$n" -v t="$total" -v ts="$total_ok" -v k="$RACE" \
  'BEGIN { printf "race %d: %d/%d succeeded, mean time %.1f s over all, %.1f s over successes\n", k, s, n, t / n, (s ? ts / s : 0) }'
rm -rf "$WORK"
