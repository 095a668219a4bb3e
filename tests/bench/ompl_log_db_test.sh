#!/usr/bin/env bash
# A real (tiny) grtc-bench run: its OMPL benchmark logs go through Debian's
# ompl_benchmark_statistics into Planner Arena's SQLite database, and the runs
# read back from it match results.jsonl (planner names, run count, solved).
# Usage: ompl_log_db_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
tool=$(command -v ompl_benchmark_statistics || true)
[ -n "$tool" ] || { echo "ompl_log_db_test: ompl_benchmark_statistics missing (Debian package ompl-demos; scripts/setup.sh installs it)"; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/scenes/tiny"
cp "$src/scenes/easy.xml" "$work/scenes/tiny/easy.xml"
"$build/bench/grtc-bench" run --scenes "$work/scenes/tiny" --approaches rrt,kpiece --runs 2 --time-limit 5 \
  --jobs 2 --out "$work/out" > "$work/run.log" 2>&1 || { cat "$work/run.log"; exit 1; }
ls "$work/out/ompl/"*.log > /dev/null
"$tool" -d "$work/db.sqlite" "$work/out/ompl/"*.log > "$work/stats.log" 2>&1 || { cat "$work/stats.log"; exit 1; }
python3 - "$work/db.sqlite" "$work/out/results.jsonl" <<'PY'
import json, sqlite3, sys
db, results = sys.argv[1], sys.argv[2]
c = sqlite3.connect(db).cursor()
rows = c.execute("SELECT e.name, p.name, r.run, r.solved, r.time FROM runs r JOIN plannerConfigs p ON r.plannerid = p.id "
                 "JOIN experiments e ON r.experimentid = e.id").fetchall()
recs = [json.loads(l) for l in open(results) if l.strip()]
want = sorted((f"{r['scene_set']}/{r['scene']}", r['approach'], r['run'], int(r['success'])) for r in recs)
got = sorted((e, p, run, int(solved)) for e, p, run, solved, t in rows)
assert len(rows) == 4, f"4 runs expected in the database, got {len(rows)}: {rows}"
assert got == want, f"database runs {got} != results.jsonl {want}"
for e, p, run, solved, t in rows:
    assert t is not None and 0 <= t <= 10, f"time {t} of {p} run {run}"
print(f"ompl_log_db_test: {len(rows)} runs read back from the database: {got}")
PY
