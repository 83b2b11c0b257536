#!/usr/bin/env bash
# scripts/demo.sh — the main job: installs what is missing, builds the mission program
# (build/demo), runs it on the embedded default terrain (plan, export, fly, sense & avoid), draws
# the paper's figures and the 3-D replay page, and prints where they are and how long it took.
# Extra arguments go to the program (e.g. --dem FILE, --config FILE, --out DIR; --help lists them).
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/deps.sh
mms_need_packages $MMS_PKGS_BUILD $MMS_PKGS_EXAMPLES $MMS_PKGS_PLOTS

mkdir -p build/logs
build_quiet() {
  if ! "$@" >build/logs/demo-build.log 2>&1; then
    tail -n 40 build/logs/demo-build.log
    echo "demo.sh: build failed (log: build/logs/demo-build.log)" >&2
    exit 2
  fi
}
build_quiet cmake --preset demo
program=mission
build_quiet cmake --build --preset demo --target "$program"

for arg in "$@"; do
  case $arg in -h|--help) exec "build/demo/examples/$program" --help;; esac
done

# The output folder: the program's default (out/<program>) unless the arguments name one.
out=out/$program
args=("$@")
user_out=0
prev=""
for arg in "$@"; do
  case $arg in --out=*) out=${arg#--out=}; user_out=1;; esac
  [ "$prev" = "--out" ] && { out=$arg; user_out=1; }
  prev=$arg
done
[ "$user_out" -eq 1 ] || args=(--out "$out" "${args[@]}")

now() { date +%s.%N; }
t0=$(now)
rc=0
"build/demo/examples/$program" "${args[@]}" || rc=$?
t1=$(now)
if [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ]; then exit "$rc"; fi
if [ ! -f "$out/path.csv" ]; then
  echo "demo.sh: $program wrote no path (exit $rc); nothing to plot in $out" >&2
  exit "$rc"
fi
"$MMS_PYTHON" scripts/plot.py "$out"
[ ! -f "$out/trajectory.csv" ] || [ ! -f scripts/replay.py ] || "$MMS_PYTHON" scripts/replay.py "$out" || rc=2  # 3-D replay page
t2=$(now)
abs=$(cd "$out" && pwd)
"$MMS_PYTHON" - "$abs" "$t0" "$t1" "$t2" <<'PY'
import json, os, sys
d, t0, t1, t2 = sys.argv[1], *map(float, sys.argv[2:])
s = json.load(open(os.path.join(d, "summary.json")))
print("demo.sh: status %s; mission %.1f s + plots %.1f s = %.1f s wall (build excluded)"
      % (s.get("status"), t1 - t0, t2 - t1, t2 - t0))
pngs = sorted(f for f in os.listdir(d) if f.endswith(".png"))
print("demo.sh: wrote %s: summary.json, CSVs, path.plan / path.waypoints / path.geojson, %d PNGs%s"
      % (d, len(pngs), ", replay.html" if os.path.exists(os.path.join(d, "replay.html")) else ""))
PY
exit "$rc"
