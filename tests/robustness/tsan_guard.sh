#!/usr/bin/env bash
# tsan_guard.sh TEST_EXE THREADED_NAME PLAIN_NAME OUT_DIR: the TSan selection guard (tests/main.cpp)
# fails a test case that starts a thread when the tsan selection leaves it out (by the include or
# the exclude filter), naming it; passes it when selected or listed in tsan_unchecked.txt; never
# fails a test case that starts none. THREADED_NAME must start a thread, PLAIN_NAME none (names
# without a comma: Catch2 splits test specs at commas; -w NoTests fails a name that matches none).
set -euo pipefail
exe=$1 threaded=$2 plain=$3 out=$4
mkdir -p "$out"
area=$(basename "$exe"); area=${area#test_}
fail() { echo "tsan_guard.sh: $*" >&2; exit 1; }

# run CASE SELECTION NAME: the test NAME under the selection file's lines; its exit code in $rc
run() {
  printf '%b' "$2" >"$out/$1.txt"
  rc=0
  MMS_TSAN_SELECTION_FILE="$out/$1.txt" "$exe" -w NoTests "$3" >"$out/$1.log" 2>&1 || rc=$?
}
message="tsan selection guard: '$area:$threaded' started"

run left-out "include\t^nothing:\n" "$threaded"
[ "$rc" -ne 0 ] || fail "'$threaded' starts a thread outside the selection and passed ($out/left-out.log)"
grep -qF "$message" "$out/left-out.log" || fail "no guard message naming '$area:$threaded' ($out/left-out.log)"

run excluded "include\t^$area:\nexclude\t^$area:\n" "$threaded"
[ "$rc" -ne 0 ] || fail "'$threaded' excluded from the selection passed ($out/excluded.log)"
grep -qF "$message" "$out/excluded.log" || fail "no guard message for the excluded test ($out/excluded.log)"

run selected "include\t^$area:\n" "$threaded"
[ "$rc" -eq 0 ] || fail "'$threaded' in the selection failed ($out/selected.log)"
! grep -qF "tsan selection guard" "$out/selected.log" || fail "a guard message for a selected test ($out/selected.log)"

run unchecked "include\t^nothing:\nunchecked\t^$area:\n" "$threaded"
[ "$rc" -eq 0 ] || fail "'$threaded' listed as unchecked failed ($out/unchecked.log)"

run plain "include\t^nothing:\n" "$plain"
[ "$rc" -eq 0 ] || fail "'$plain' starts no thread and failed outside the selection ($out/plain.log)"
echo "tsan_guard.sh: left out and excluded fail naming the test; selected, listed and thread-free pass"
