#!/usr/bin/env bash
# Guided-RTC sessions of the LCM system under packet loss (issue 14 §2): the
# quick profile's heuristic sessions (T_overall 60 s, T_pushing 10 s) on every
# scene and seed at every loss level, each session in a network namespace of
# its own whose loopback drops that share of the UDP packets, IP fragments
# included (scripts/lossy_netns.sh: nftables, one host, MTU 1500). The levels
# run interleaved, scene by scene and seed by seed, in an order that rotates,
# so a machine loaded by others slows every level alike.
#
#   scripts/bench_loss.sh [--scenes "FILES"] [--seeds "1 2"] [--levels "0 5 10 20"]
#                         [--workers N] [--out DIR]
#   scripts/bench_loss.sh --summary DIR [--levels "..."]   # the summary of a run again
#
# One grtc-sim, N grtc-workers (default 1: with --race 1 each seed plans the
# same subproblems at every level, so the levels differ by the network only)
# and grtc-coordinator per session. Prints one line per session and, per
# level, success, mean session time and its ratio to the first level, resends
# per session, the loss nftables measured, the same over the sessions that
# succeeded at every level (and the median of their per-session ratios), and
# the delivery per channel:
# what the channel's receiver took (bus counts: accepted + duplicates) over
# what its senders published, summed over the level's sessions (receivers
# start before and stop after the coordinator: ratios at 0 % are a little
# below 1 for periodic channels, so the last column divides by the first
# level's). Everything stays in DIR (default results/loss-<time>).
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BIN=${GRTC_BUILD_DIR:-build}
[[ $BIN == /* ]] || BIN="$ROOT/$BIN"

# ---- one session, inside the namespace ---------------------------------------
if [[ ${1:-} == --inner ]]; then
  DIR=$2 SCENE=$3 SEED=$4 WORKERS=$5 TLIMIT=$6 PLIMIT=$7
  export LCM_DEFAULT_URL="udpm://239.255.76.91:7753?ttl=0"  # in a namespace of its own: no other bus hears it
  PIDS=()
  stop_all() {
    for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null; done
    for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null; done
  }
  trap stop_all EXIT
  # The coordinator first (it waits for the system), so that it hears all the
  # state server and the workers publish.
  timeout 180 "$BIN"/planner/grtc-coordinator --source heuristic --seed "$SEED" --time-limit "$TLIMIT" \
    --push-time-limit "$PLIMIT" --min-workers "$WORKERS" --log-dir "$DIR" --session-id "loss-s$SEED" --json \
    >"$DIR/result.json" 2>"$DIR/coordinator.log" &
  COORD=$!
  sleep 0.2
  "$BIN"/simulator/grtc-sim --scene "$SCENE" 2>"$DIR/sim.log" &
  PIDS+=($!)
  for ((i = 1; i <= WORKERS; i++)); do
    "$BIN"/planner/grtc-worker --id "worker-$i" 2>"$DIR/worker-$i.log" &
    PIDS+=($!)
  done
  wait "$COORD"
  echo $? >"$DIR/exit_code"
  exit 0
fi

SCENES=$(ls scenes/bench/scene_*.xml)
SEEDS="1 2"
LEVELS="0 5 10 20"
WORKERS=1
TLIMIT=60
PLIMIT=10
OUT="results/loss-$(date -u +%Y%m%d-%H%M%S)"
SUMMARY_ONLY=0
while (($#)); do
  case "$1" in
    --summary) OUT=$2; SUMMARY_ONLY=1; shift 2 ;;
    --scenes) SCENES=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --levels) LEVELS=$2; shift 2 ;;
    --workers) WORKERS=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    *) echo "bench_loss.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[[ $WORKERS =~ ^[1-9][0-9]*$ ]] || { echo "bench_loss.sh: --workers '$WORKERS': a positive number" >&2; exit 2; }
for l in $LEVELS; do
  [[ $l =~ ^[0-9]+(\.[0-9])?$ ]] || { echo "bench_loss.sh: --levels: '$l' is not a percentage" >&2; exit 2; }
done
for s in $SCENES; do [[ -f $s ]] || { echo "bench_loss.sh: scene $s: no such file" >&2; exit 2; }; done
for exe in simulator/grtc-sim planner/grtc-worker planner/grtc-coordinator; do
  ((SUMMARY_ONLY)) || [[ -x $BIN/$exe ]] || { echo "bench_loss.sh: $BIN/$exe not built" >&2; exit 2; }
done
((!SUMMARY_ONLY)) || [[ -f $OUT/sessions.txt ]] || { echo "bench_loss.sh: --summary $OUT: no sessions.txt" >&2; exit 2; }
[[ $OUT == /* ]] || OUT="$ROOT/$OUT"
mkdir -p "$OUT"
read -ra LV <<<"$LEVELS"
num() { sed -nE "s/.*\"$1\":([-0-9.e+]+|true|false).*/\1/p" "$2" | head -n 1; }

if ((!SUMMARY_ONLY)); then
echo "bench_loss: $(date -u +%FT%TZ), $(hostname), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), commit ${GRTC_COMMIT:-$(git rev-parse --short HEAD 2>/dev/null)}" |
  tee "$OUT/header.txt"
printf "%-14s %4s %6s %8s %10s %8s\n" scene seed loss% success time_s resends | tee "$OUT/sessions.txt"
k=0
for scene in $SCENES; do
  for seed in $SEEDS; do
    for ((j = 0; j < ${#LV[@]}; j++)); do
      level=${LV[$(((j + k) % ${#LV[@]}))]}
      name="$(basename "$scene" .xml)_s${seed}_l${level}"
      dir="$OUT/$name"
      rm -rf "$dir" && mkdir -p "$dir"
      scripts/lossy_netns.sh --loss "$level" --counters "$dir/nft.txt" -- \
        "$ROOT/scripts/bench_loss.sh" --inner "$dir" "$ROOT/$scene" "$seed" "$WORKERS" "$TLIMIT" "$PLIMIT" \
        2>"$dir/netns.log"
      ok=$(num success "$dir/result.json")
      t=$(num planning_time_s "$dir/result.json")
      r=$(sed -nE 's/.*"resends":\{[^}]*"total":([0-9]+).*/\1/p' "$dir/result.json")
      printf "%-14s %4s %6s %8s %10s %8s\n" "$(basename "$scene" .xml)" "$seed" "$level" "${ok:-none}" "${t:--}" "${r:--}" |
        tee -a "$OUT/sessions.txt"
    done
    k=$((k + 1))
  done
done
fi

# ---- the summary ---------------------------------------------------------------
# Bus counts of one process log: "CHANNEL accepted duplicate published" lines.
counts_of() {
  grep -h "GRTC_" "$1" 2>/dev/null | grep -E "(accepted|published)" | tail -n 1 |
    grep -oE "GRTC_[A-Z_]+: [^;]*" | awk -F': ' '{
      a = 0; d = 0; p = 0; n = split($2, f, ", ");
      for (i = 1; i <= n; i++) { split(f[i], w, " "); if (w[2] == "accepted") a = w[1]; if (w[2] == "duplicate") d = w[1]; if (w[2] == "published") p = w[1] }
      print $1, a, d, p }'
}
{
  echo
  echo "per level (sessions in $OUT):"
  printf "%6s %9s %12s %7s %17s %14s\n" loss% success mean_time_s ratio resends/session nft_dropped%
  base=""
  for level in "${LV[@]}"; do
    n=0 okn=0 tsum=0 rsum=0 seen=0 dropped=0
    for dir in "$OUT"/*_l"$level"; do
      [[ -f $dir/result.json ]] || continue
      t=$(num planning_time_s "$dir/result.json")
      [[ -n $t ]] || continue
      n=$((n + 1))
      [[ $(num success "$dir/result.json") == true ]] && okn=$((okn + 1))
      tsum=$(awk -v a="$tsum" -v b="$t" 'BEGIN { print a + b }')
      r=$(sed -nE 's/.*"resends":\{[^}]*"total":([0-9]+).*/\1/p' "$dir/result.json")
      rsum=$((rsum + ${r:-0}))
      read -r s d < <(sed -nE 's/.*: ([0-9]+) UDP packets.* ([0-9]+) dropped.*/\1 \2/p' "$dir/nft.txt" 2>/dev/null)
      seen=$((seen + ${s:-0})) dropped=$((dropped + ${d:-0}))
    done
    ((n)) || continue
    mean=$(awk -v a="$tsum" -v n="$n" 'BEGIN { printf "%.2f", a / n }')
    [[ -n $base ]] || base=$mean
    awk -v l="$level" -v ok="$okn" -v n="$n" -v m="$mean" -v b="$base" -v r="$rsum" -v s="$seen" -v d="$dropped" \
      'BEGIN { printf "%6s %4d/%-4d %12.2f %7.3f %17.2f %14.1f\n", l, ok, n, m, m / b, r / n, s ? 100 * d / s : 0 }'
  done
  echo
  echo "sessions that succeeded at every level (times in s; ratios to the first level):"
  awk -v levels="$LEVELS" 'NR > 1 { k = $1 " " $2; t[k, $3] = $5; ok[k, $3] = $4; keys[k] = 1 }
    END {
      nl = split(levels, L, " ")
      for (k in keys) {
        all = 1; for (i = 1; i <= nl; i++) if (ok[k, L[i]] != "true") all = 0
        if (!all) continue
        n++; for (i = 1; i <= nl; i++) { sum[i] += t[k, L[i]]; r[i, n] = t[k, L[i]] / t[k, L[1]] }
      }
      if (!n) { print "  none"; exit }
      printf "%6s %9s %12s %7s %21s\n", "loss%", "sessions", "mean_time_s", "ratio", "median_session_ratio"
      for (i = 1; i <= nl; i++) {
        m = 0; for (j = 1; j <= n; j++) v[j] = r[i, j]
        for (a = 1; a <= n; a++) for (b = a + 1; b <= n; b++) if (v[b] < v[a]) { x = v[a]; v[a] = v[b]; v[b] = x }
        med = (n % 2) ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
        printf "%6s %9d %12.2f %7.3f %21.3f\n", L[i], n, sum[i] / n, sum[i] / sum[1], med
      }
    }' "$OUT/sessions.txt"
  echo
  echo "delivery per channel (received by its receiver / published by its senders, all sessions of the level):"
  for level in "${LV[@]}"; do
    for dir in "$OUT"/*_l"$level"; do
      [[ -d $dir ]] || continue
      counts_of "$dir/coordinator.log" | sed "s/^/$level coordinator /"
      counts_of "$dir/sim.log" | sed "s/^/$level sim /"
      for w in "$dir"/worker-*.log; do counts_of "$w" | sed "s/^/$level worker$( [[ $w == *worker-1.log ]] && echo 1) /"; done
    done
  done | awk -v levels="$LEVELS" '
    # receiver of each channel (one host: every receiver loses the same datagrams)
    BEGIN {
      recv["GRTC_SCENE"] = "coordinator"; recv["GRTC_WORLD_STATE"] = "coordinator"; recv["GRTC_EXEC_STATUS"] = "coordinator"
      recv["GRTC_WORKER_HEARTBEAT"] = "coordinator"; recv["GRTC_PLAN_RESULT"] = "coordinator"; recv["GRTC_PLAN_PROGRESS"] = "coordinator"
      recv["GRTC_PLAN_REQUEST"] = "worker1"; recv["GRTC_PLAN_REQUEST_MARGINED"] = "worker1"; recv["GRTC_PLAN_CANCEL"] = "worker1"
      recv["GRTC_EXEC_REQUEST"] = "sim"
      nl = split(levels, L, " ")
    }
    { level = $1; who = $2; ch = $3; pub[level, ch] += $6; if ((ch in recv) && recv[ch] == who) got[level, ch] += $4 + $5; chans[ch] = 1 }
    END {
      printf "%-24s", "channel"; for (i = 1; i <= nl; i++) printf " %17s", L[i] "%: got/sent"; printf " %12s\n", "last/first"
      for (ch in recv) {
        if (!(ch in chans)) continue
        printf "%-24s", ch
        for (i = 1; i <= nl; i++) {
          p = pub[L[i], ch]; g = got[L[i], ch]
          printf " %7d/%-5d %4s", g, p, p ? sprintf("%.2f", g / p) : "-"
        }
        p1 = pub[L[1], ch]; pn = pub[L[nl], ch]
        if (p1 && pn && got[L[1], ch]) printf " %12.2f", (got[L[nl], ch] / pn) / (got[L[1], ch] / p1)
        printf "\n"
      }
    }'
} | tee "$OUT/summary.txt"
