#!/usr/bin/env bash
# Physics with yawed cylinders (BENCHMARKS.md, "Yaw invariance"): for every
# scene of the given sets, `grtc-bench physics` as the file is and with every
# cylinder at random yaws (seeds 1..N), with our plane-cylinder contacts and
# with MuJoCo 2.2.2's own, in one run; then the yaw spread of the built-in
# pushes for both. Prints a markdown table; raw JSON in OUT.
#   scripts/bench_yaw_physics.sh [--sets "scenes/bench scenes/bench_real"] [--seeds 3] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
SETS="scenes/bench scenes/bench_real"
SEEDS=3
OUT=results/yaw_physics
while (($#)); do
  case "$1" in
    --sets) SETS=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    *) echo "bench_yaw_physics.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
B=build/bench/grtc-bench
[[ -x $B ]] || { echo "bench_yaw_physics.sh: $B missing: run scripts/setup.sh" >&2; exit 2; }
command -v python3 >/dev/null || { echo "bench_yaw_physics.sh: needs python3 (apt install python3)" >&2; exit 2; }
mkdir -p "$OUT"
for fn in grtc mujoco; do
  for set in $SETS; do
    [[ -d $set ]] || continue
    for scene in "$set"/*.xml; do
      for seed in $(seq 0 "$SEEDS"); do
        key="$fn-$(basename "$set")-$(basename "$scene" .xml)-yaw$seed"
        echo "[$(date +%T)] $key" >&2
        $B physics --scene "$scene" --yaw-seed "$seed" --yaw-draws 0 --repeats 1 --plane-cylinder "$fn" --json \
          >"$OUT/$key.json"
      done
    done
  done
  $B physics --yaw-draws 8 --repeats 3 --plane-cylinder "$fn" --json >"$OUT/$fn-spread.json"
done
python3 - "$OUT" "$SETS" <<'PY'
import glob, json, os, sys
out, sets = sys.argv[1], sys.argv[2].split()
def rows(pattern):
    for f in sorted(glob.glob(os.path.join(out, pattern))):
        yield os.path.basename(f), json.load(open(f))["rows"][0]
print("| contacts | set | yaws | scene runs | with restarts | restarts (object_tipped) | median RTF (cpu) |")
print("|---|---|---|---|---|---|---|")
for fn in ("grtc", "mujoco"):
    for s in sets:
        name = os.path.basename(s.rstrip("/"))
        for label, pat in (("as in the file", "yaw0"), ("random", "yaw[1-9]*")):
            rs = [r for _, r in rows(f"{fn}-{name}-scene_*-{pat}.json")]
            if not rs: continue
            rtf = sorted(r["rtf_cpu"] for r in rs)[len(rs) // 2]
            tipped = sum(r["restart_reasons"].get("object_tipped", 0) for r in rs)
            print(f"| {fn} | {name} | {label} | {len(rs)} | {sum(r['restarts'] > 0 for r in rs)} | "
                  f"{sum(r['restarts'] for r in rs)} ({tipped}) | {rtf:.0f}x |")
print()
print("| contacts | yaw spread of the built-in pushes (worst mm, case) | runs stopped by a violation yaw 0 has not | RTF built-in scene (wall / cpu) |")
print("|---|---|---|---|")
for fn in ("grtc", "mujoco"):
    r = json.load(open(os.path.join(out, f"{fn}-spread.json")))["rows"][0]
    y = r["yaw_spread"]
    print(f"| {fn} | {y['max_mm']:.2f} ({y['worst_case']}) | {y['new_violations']} of {y['runs']} | {r['rtf']:.0f}x / {r['rtf_cpu']:.0f}x |")
PY
