#!/usr/bin/env bash
# Guided-RTC sessions across the hosts of a lab (scripts/lab.sh: sim, worker
# and console namespaces, each link dropping that share of the packets on
# arrival, IP fragments included: nftables) at several loss levels: issue 14
# §2's benchmark across hosts. The quick profile's heuristic sessions
# (T_overall 60 s, T_pushing 10 s), levels interleaved scene by scene and seed
# by seed in a rotating order, so a machine loaded by others slows every level
# alike. One line per session, then per level: success, mean session time and
# its ratio to the first level, resends per session. scripts/bench_loss.sh is
# the same on one host.
#
#   scripts/bench_lab_loss.sh [--scenes "FILES"] [--seeds "1 2"] [--levels "0 5 10 20"]
#                             [--workers N] [--port P] [--out DIR]
# Exit codes: 0 every session ran (failed sessions are results), 2 bad input.
set -uo pipefail
cd "$(dirname "$0")/.."
SCENES=$(ls scenes/bench/scene_*.xml)
SEEDS="1 2"
LEVELS="0 5 10 20"
WORKERS=1
PORT=7699
OUT="results/lab-loss-$(date -u +%Y%m%d-%H%M%S)"
while (($#)); do
  case "$1" in
    --scenes) SCENES=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --levels) LEVELS=$2; shift 2 ;;
    --workers) WORKERS=$2; shift 2 ;;
    --port) PORT=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    *) echo "bench_lab_loss.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[[ $WORKERS =~ ^[1-9][0-9]*$ ]] || { echo "bench_lab_loss.sh: --workers '$WORKERS': a positive number" >&2; exit 2; }
for l in $LEVELS; do
  [[ $l =~ ^[0-9]+$ ]] || { echo "bench_lab_loss.sh: --levels: '$l' is not a whole percentage" >&2; exit 2; }
done
for s in $SCENES; do [[ -f $s ]] || { echo "bench_lab_loss.sh: scene $s: no such file" >&2; exit 2; }; done
mkdir -p "$OUT"
read -ra LV <<<"$LEVELS"
num() { sed -nE "s/.*\"$1\":([-0-9.e+]+|true|false).*/\1/p" "$2" | head -n 1; }
echo "bench_lab_loss: $(date -u +%FT%TZ), $(hostname), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), commit $(git rev-parse --short HEAD 2>/dev/null)" |
  tee "$OUT/header.txt"
printf "%-14s %4s %6s %8s %10s %8s\n" scene seed loss% success time_s resends | tee "$OUT/sessions.txt"
k=0
for scene in $SCENES; do
  for seed in $SEEDS; do
    for ((j = 0; j < ${#LV[@]}; j++)); do
      level=${LV[$(((j + k) % ${#LV[@]}))]}
      dir="$OUT/$(basename "$scene" .xml)_s${seed}_l${level}"
      rm -rf "$dir"
      scripts/lab.sh --scene "$scene" --workers "$WORKERS" --loss "$level" --port "$PORT" --run-dir "$dir" \
        -- --seed "$seed" --time-limit 60 --push-time-limit 10 --json >"$dir.stdout" 2>"$dir.stderr"
      result="$dir.stdout"  # lab.sh prints the coordinator's stdout (--json) at the end
      ok=$(num success "$result")
      t=$(num planning_time_s "$result")
      r=$(sed -nE 's/.*"resends":\{[^}]*"total":([0-9]+).*/\1/p' "$result" 2>/dev/null)
      printf "%-14s %4s %6s %8s %10s %8s\n" "$(basename "$scene" .xml)" "$seed" "$level" "${ok:-none}" "${t:--}" "${r:--}" |
        tee -a "$OUT/sessions.txt"
    done
    k=$((k + 1))
  done
done
echo
printf "%6s %9s %12s %7s %16s\n" loss% success mean_time_s ratio resends/session | tee "$OUT/summary.txt"
awk -v levels="$LEVELS" 'NR > 1 && $5 != "-" {
    n[$3]++; ok[$3] += ($4 == "true"); t[$3] += $5; if ($6 != "-") r[$3] += $6 }
  END { split(levels, L, " "); for (i = 1; i in L; i++) { l = L[i]; if (!n[l]) continue
      m = t[l] / n[l]; if (i == 1) base = m
      printf "%6s %5d/%-3d %12.1f %7.3f %16.2f\n", l, ok[l], n[l], m, base ? m / base : 0, r[l] / n[l] } }' \
  "$OUT/sessions.txt" | tee -a "$OUT/summary.txt"
