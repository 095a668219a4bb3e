#!/usr/bin/env bash
# The reach beside the actions (issue 12 §3) on the LCM system: grtc-sim and
# two grtc-workers, the quick profile's budgets (T_overall 60 s, T_pushing
# 10 s), the heuristic source, three ways of using the two workers, session
# by session in the same run (the order rotates with the seed):
#   beside      the default: one worker plans the reach from the latest state
#               while the other plans the actions
#   interleave  --interleave-reach --race 2: probes between the actions, every
#               subproblem raced on both workers
#   kpiece      --source none --race 2: KPIECE's reach alone, raced on both
#               workers (the baseline a session must never be below)
#   scripts/bench_reach_beside.sh [--scenes DIR] [--seeds N] [--variants a,b] [--port P] [--out DIR]
# Prints one line per session and a summary per variant; one JSON line per
# session goes to OUT/sessions.jsonl (default results/reach_beside), session
# logs and coordinator output to OUT/logs.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${GRTC_BUILD_DIR:-build}
SCENES_DIR=scenes/bench_real
SEEDS=2
VARIANTS=beside,interleave,kpiece
PORT=7752
OUT=results/reach_beside
while (($#)); do
  case "$1" in
    --scenes) SCENES_DIR=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --variants) VARIANTS=$2; shift 2 ;;
    --port) PORT=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    *) echo "bench_reach_beside.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[[ -d $SCENES_DIR ]] || { echo "bench_reach_beside.sh: --scenes: '$SCENES_DIR' is not a directory" >&2; exit 2; }
IFS=, read -r -a variants <<<"$VARIANTS"
for v in "${variants[@]}"; do
  case $v in beside | interleave | kpiece) ;; *) echo "bench_reach_beside.sh: unknown variant '$v'" >&2; exit 2 ;; esac
done
export LCM_DEFAULT_URL="udpm://239.255.76.91:$PORT?ttl=0"
scripts/multicast_route.sh
mkdir -p "$OUT/logs"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
field() { sed -E "s/.*\"$1\":([-0-9.e+]+|true|false).*/\1/" <<<"$2"; }

flags_of() {
  case $1 in
    beside) echo "--source heuristic" ;;
    interleave) echo "--source heuristic --interleave-reach --race 2" ;;
    kpiece) echo "--source none --race 2" ;;
  esac
}

run_session() {  # variant scene seed -> the coordinator's JSON line
  "$BIN"/simulator/grtc-sim --scene "$2" 2>/dev/null &
  local sim=$!
  "$BIN"/planner/grtc-worker 2>/dev/null &
  local w1=$!
  "$BIN"/planner/grtc-worker 2>/dev/null &
  local w2=$!
  # shellcheck disable=SC2046
  "$BIN"/planner/grtc-coordinator $(flags_of "$1") --seed "$3" --min-workers 2 --time-limit 60 \
    --push-time-limit 10 --log-dir "$OUT/logs" --session-id "$1-$(basename "$2" .xml)-s$3" --json \
    2>"$OUT/logs/$1-$(basename "$2" .xml)-s$3.coordinator.log" || true
  kill -TERM "$sim" "$w1" "$w2"
  wait "$sim" "$w1" "$w2" 2>/dev/null || true
}

echo "machine: $(nproc) cores, $(uname -r); commit $(git rev-parse --short HEAD 2>/dev/null || echo '?'); $(date -u +%FT%TZ)"
printf "%-12s %-12s %4s %8s %8s %s\n" variant scene seed success time_s how
: >"$OUT/sessions.jsonl"
n=${#variants[@]}
for scene in "$SCENES_DIR"/*.xml; do
  for ((seed = 1; seed <= SEEDS; seed++)); do
    for ((k = 0; k < n; k++)); do
      v=${variants[$(((k + seed) % n))]}
      line=$(run_session "$v" "$scene" "$seed")
      [[ -n $line ]] || line='{"success":false,"planning_time_s":60,"failure_reason":"no output"}'
      ok=$(field success "$line") t=$(field planning_time_s "$line")
      how=$(field reached_by_background "$line")
      [[ $how == true ]] && how="beside" || how=""
      printf "%-12s %-12s %4d %8s %8.1f %s\n" "$v" "$(basename "$scene" .xml)" "$seed" "$ok" "$t" "$how"
      printf '{"variant":"%s","scene":"%s","seed":%d,"result":%s}\n' "$v" "$scene" "$seed" "$line" >>"$OUT/sessions.jsonl"
    done
  done
done
echo "summary (time over all sessions; a failure counts its time, at most T_overall):"
python3 - "$OUT/sessions.jsonl" <<'EOF'
import json, sys, collections
rows = [json.loads(l) for l in open(sys.argv[1])]
by = collections.OrderedDict()
for r in rows: by.setdefault(r["variant"], []).append(r)
for v, rs in by.items():
    ok = sum(1 for r in rs if r["result"].get("success"))
    t = [min(60.0, r["result"].get("planning_time_s", 60.0)) for r in rs]
    beside = sum(1 for r in rs if r["result"].get("reached_by_background"))
    print(f"{v:<12} {ok}/{len(rs)} ({100*ok/len(rs):.0f} %)  mean {sum(t)/len(t):.1f} s  reached beside: {beside}")
per = collections.defaultdict(lambda: collections.defaultdict(int))
for r in rows: per[r["scene"].split("/")[-1]][r["variant"]] += bool(r["result"].get("success"))
print("per scene: " + "; ".join(f"{s} " + " ".join(f"{v}={per[s][v]}" for v in by) for s in sorted(per)))
EOF
