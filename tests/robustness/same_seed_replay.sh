#!/usr/bin/env bash
# tests/robustness/same_seed_replay.sh MISSION WORKDIR [ARGS...] — determinism: the mission program
# run twice with the same seed, on 1 and on 2 threads, must write the same trajectory.csv byte for
# byte except the wall-clock column solve_ms (a timing, not a result), and identical events.csv,
# path.csv, obstacles.csv. A short, time-limited flight (exit 0 or 1 both mean "it ran").
set -u
prog=$1 work=$2
shift 2
rm -rf "$work"
mkdir -p "$work"
for th in 1 2; do
  "$prog" --seed 5 --threads "$th" "$@" --out "$work/threads$th" >"$work/threads$th.stdout" 2>"$work/threads$th.stderr"
  rc=$?
  if [ "$rc" -gt 1 ]; then echo "FAIL: threads $th exit $rc"; cat "$work/threads$th.stderr"; exit 1; fi
  [ -s "$work/threads$th/trajectory.csv" ] || { echo "FAIL: threads $th wrote no trajectory.csv"; exit 1; }
done
exec /usr/bin/python3 - "$work/threads1" "$work/threads2" <<'PY'
import sys
a_dir, b_dir = sys.argv[1], sys.argv[2]

def without_timing(path):
    lines = open(path, "rb").read().split(b"\n")
    header = lines[0].split(b",")
    drop = header.index(b"solve_ms") if b"solve_ms" in header else -1
    return [b",".join(f for i, f in enumerate(l.split(b",")) if i != drop) for l in lines]

ta, tb = without_timing(f"{a_dir}/trajectory.csv"), without_timing(f"{b_dir}/trajectory.csv")
if len(ta) < 10:
    sys.exit(f"FAIL: only {len(ta)} trajectory lines: nothing was flown")
if ta != tb:
    row = next(i for i, (x, y) in enumerate(zip(ta, tb)) if x != y) if len(ta) == len(tb) else min(len(ta), len(tb))
    sys.exit(f"FAIL: trajectory.csv differs between 1 and 2 threads at line {row + 1} ({len(ta)} vs {len(tb)} lines)")
for name in ("events.csv", "path.csv", "obstacles.csv"):
    if open(f"{a_dir}/{name}", "rb").read() != open(f"{b_dir}/{name}", "rb").read():
        sys.exit(f"FAIL: {name} differs between 1 and 2 threads")
print(f"ok: {len(ta) - 2} trajectory rows identical on 1 and 2 threads (solve_ms excluded)")
PY
