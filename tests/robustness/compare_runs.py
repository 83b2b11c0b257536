#!/usr/bin/env python3
"""tests/robustness/compare_runs.py A_DIR B_DIR LABEL — two mission outputs must be the same run:
trajectory.csv byte for byte except the wall-clock column solve_ms (a timing, not a result), and
events.csv, path.csv, obstacles.csv identical. Exit 1 naming the first difference."""
import sys

a_dir, b_dir, label = sys.argv[1], sys.argv[2], sys.argv[3]


def without_timing(path):
    lines = open(path, "rb").read().split(b"\n")
    header = lines[0].split(b",")
    drop = header.index(b"solve_ms") if b"solve_ms" in header else -1
    return [b",".join(f for i, f in enumerate(l.split(b",")) if i != drop) for l in lines]


ta, tb = without_timing(f"{a_dir}/trajectory.csv"), without_timing(f"{b_dir}/trajectory.csv")
if len(ta) < 10:
    sys.exit(f"FAIL: only {len(ta)} trajectory lines: nothing was flown")
if ta != tb:
    row = next((i for i, (x, y) in enumerate(zip(ta, tb)) if x != y), min(len(ta), len(tb)))
    sys.exit(f"FAIL: trajectory.csv differs ({label}) at line {row + 1} ({len(ta)} vs {len(tb)} lines)")
for name in ("events.csv", "path.csv", "obstacles.csv"):
    if open(f"{a_dir}/{name}", "rb").read() != open(f"{b_dir}/{name}", "rb").read():
        sys.exit(f"FAIL: {name} differs ({label})")
print(f"ok: {len(ta) - 2} trajectory rows identical ({label}; solve_ms excluded)")
