#!/usr/bin/env bash
# tests/robustness/cross_compiler_replay.sh MISSION_A MISSION_B WORKDIR [ARGS...] — determinism
# across builds: the mission program built twice (e.g. build/release with g++, build/clang with
# clang++) and run with the same seed must write the same trajectory (compare_runs.py).
# A missing program (e.g. the release tree not built before the clang stage) skips: exit 77 with
# one line, a failure under CI=true (scripts/test.sh builds the release tree first).
set -u
a=$1 b=$2 work=$3
shift 3
for prog in "$a" "$b"; do
  if [ ! -x "$prog" ]; then
    echo "skipped: $prog is not built (run the release stage first: scripts/test.sh --stage release)"
    [ "${CI:-}" = true ] && exit 1
    exit 77
  fi
done
rm -rf "$work"
mkdir -p "$work"
for side in a b; do
  prog=${!side}
  "$prog" --seed 5 --threads 2 "$@" --out "$work/$side" >"$work/$side.stdout" 2>"$work/$side.stderr"
  rc=$?
  if [ "$rc" -gt 1 ]; then echo "FAIL: $prog exit $rc"; cat "$work/$side.stderr"; exit 1; fi
done
exec /usr/bin/python3 "$(dirname "$0")/compare_runs.py" "$work/a" "$work/b" "$a vs $b"
