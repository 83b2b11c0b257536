#!/usr/bin/env bash
# scripts/demo.sh — the main job: installs what is missing, builds the examples (build/demo), runs
# the most complete mission program on the embedded default terrain, and draws its plots.
# Extra arguments go to the program (e.g. --dem FILE, --out DIR; --help lists them).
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
# The main job: the mission program once it exists, else the most complete example.
program=valley_way_out
[ -f examples/mission.cpp ] && program=mission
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

rc=0
"build/demo/examples/$program" "${args[@]}" || rc=$?
if [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ]; then exit "$rc"; fi
if [ ! -f "$out/path.csv" ]; then
  echo "demo.sh: $program wrote no path (exit $rc); nothing to plot in $out" >&2
  exit "$rc"
fi
"$MMS_PYTHON" scripts/plot.py "$out"
echo "demo.sh: $program wrote $(cd "$out" && pwd) (summary.json, CSVs, PNG plots)"
[ ! -f "$out/trajectory.csv" ] || "$MMS_PYTHON" scripts/replay.py "$out" || rc=2  # 3-D replay page
exit "$rc"
