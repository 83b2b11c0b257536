#!/usr/bin/env bash
# tests/robustness/cross_compiler_replay.sh MISSION_A MISSION_B WORKDIR [ARGS...] — determinism
# across builds: the mission program built twice (e.g. build/release with g++, build/clang with
# clang++) and run with the same seed must write the same trajectory (compare_runs.py).
set -u
a=$1 b=$2 work=$3
shift 3
rm -rf "$work"
mkdir -p "$work"
for side in a b; do
  prog=${!side}
  "$prog" --seed 5 --threads 2 "$@" --out "$work/$side" >"$work/$side.stdout" 2>"$work/$side.stderr"
  rc=$?
  if [ "$rc" -gt 1 ]; then echo "FAIL: $prog exit $rc"; cat "$work/$side.stderr"; exit 1; fi
done
exec /usr/bin/python3 "$(dirname "$0")/compare_runs.py" "$work/a" "$work/b" "$a vs $b"
