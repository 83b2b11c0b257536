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
exec /usr/bin/python3 "$(dirname "$0")/compare_runs.py" "$work/threads1" "$work/threads2" "1 vs 2 threads"
