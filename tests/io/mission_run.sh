#!/usr/bin/env bash
# tests/io/mission_run.sh MISSION WORKDIR CASE EXIT STATUS [ARGS...] — runs the mission program on
# one case (valley*: the embedded terrain; aosta*: the real SRTM tile from ../shared, skipped with
# a message when absent, failed under CI=true) with ARGS (a short leg), expects exit code EXIT and
# summary status STATUS, and checks the output with check_mission_output.py.
set -u
prog=$1 work=$2 case=$3 want_rc=$4 want_status=$5
shift 5
here=$(cd "$(dirname "$0")" && pwd)
out=$work/$case
rm -rf "$out"
mkdir -p "$work"
geo=()
case $case in
  valley*) args=() ;;
  aosta*)
    dem=${MMS_SHARED_DATA_DIR:-}/dem/N45E007_srtm3/N45E007.hgt
    if [ ! -f "$dem" ]; then
      if [ "${CI:-}" = true ]; then echo "FAIL: shared data $dem missing, and CI must have it"; exit 1; fi
      echo "skipped: shared data $dem not present (a clone without ../shared)"; exit 0
    fi
    args=(--dem "$dem"); geo=(--geographic) ;;
  *) echo "FAIL: unknown case $case"; exit 1 ;;
esac
"$prog" "${args[@]}" "$@" --out "$out" 2>"$work/$case.stderr"
rc=$?
[ "$rc" -eq "$want_rc" ] || { echo "FAIL: exit $rc, expected $want_rc"; cat "$work/$case.stderr"; exit 1; }
flown=()
[ -f "$out/trajectory.csv" ] && flown=(--flown)
# The solve rate asked, if any, is checked against the one recorded and flown.
rate=()
for ((i = 1; i <= $#; ++i)); do [ "${!i}" = --solve-hz ] && { j=$((i + 1)); rate=(--solve-hz "${!j}"); }; done
# The controller asked, if any, likewise.
ctl=()
for ((i = 1; i <= $#; ++i)); do [ "${!i}" = --controller ] && { j=$((i + 1)); ctl=(--controller "${!j}"); }; done
exec /usr/bin/python3 "$here/check_mission_output.py" "$out" --status "$want_status" "${geo[@]}" "${flown[@]}" "${rate[@]}" "${ctl[@]}"
