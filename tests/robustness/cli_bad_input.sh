#!/usr/bin/env bash
# tests/robustness/cli_bad_input.sh MISSION WORKDIR CASE NEEDLE ARGS... — one cell of the bad-input
# matrix for the mission program (the classes tests/io/mission_bad_input.sh does not cover: NaN/inf
# values, wrong entry sizes, out-of-range and huge numbers): with ARGS it must exit 2 with exactly
# one stderr line containing NEEDLE, print nothing on stdout and leave no output files behind.
set -u
prog=$1 work=$2 case=$3 needle=$4
shift 4
dir=$work/$case
rm -rf "$dir"
mkdir -p "$dir"
out=$dir/out
timeout 60 "$prog" "$@" --out "$out" >"$dir/stdout" 2>"$dir/stderr"
rc=$?
fail() { echo "FAIL ($case): $*"; echo "stderr:"; cat "$dir/stderr"; exit 1; }
[ "$rc" -eq 2 ] || fail "exit code $rc, expected 2"
[ "$(wc -l <"$dir/stderr")" -eq 1 ] || fail "$(wc -l <"$dir/stderr") lines on stderr, expected 1"
grep -qF -- "$needle" "$dir/stderr" || fail "stderr does not name the problem ('$needle')"
[ -s "$dir/stdout" ] && fail "wrote to stdout: $(head -c 200 "$dir/stdout")"
if [ -e "$out" ] && [ -n "$(ls -A "$out")" ]; then fail "left output: $(ls -A "$out")"; fi
echo "ok ($case): $(cat "$dir/stderr")"
