#!/usr/bin/env bash
# tests/robustness/campaign_encounter_replay.sh CAMPAIGN WORKDIR MISSION EVENT ARGS... — one drawn
# encounter mission replayed (campaign --encounters --replay MISSION ARGS...): at least one intruder
# of it is an NMAC without avoidance and none is with it, the flight ends ok with the promised 50 m
# of terrain clearance, and its events.csv has a line matching EVENT (a grep pattern over
# "t_s,kind,detail": what the avoidance is expected to do there).
set -u
prog=$1 work=$2 mission=$3 event=$4
shift 4
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work"
mkdir -p "$work"
"$prog" --encounters "$@" --threads 1 --replay "$mission" --out "$work/replay" >"$work/replay.log" 2>&1 ||
  fail "replay of mission $mission: $(cat "$work/replay.log")"
header=$(grep -m1 '^mission,' "$work/replay.log") || fail "no encounter header in the replay's output"
rows=$(grep "^$mission," "$work/replay.log")
[ -n "$rows" ] || fail "no encounter row of mission $mission"
col() { echo "$header" | tr ',' '\n' | grep -nx "$1" | cut -d: -f1; }
an=$(col avoid_nmac) on=$(col off_nmac) ao=$(col avoid_outcome) ac=$(col avoid_min_clearance_m) ar=$(col avoid_min_range_m)
[ -n "$an" ] && [ -n "$on" ] && [ -n "$ao" ] && [ -n "$ac" ] && [ -n "$ar" ] || fail "missing columns in: $header"
unmitigated=0
while IFS=, read -r -a f; do
  id="mission ${f[0]} intruder ${f[1]}"
  [ "${f[$((on - 1))]}" = 1 ] && unmitigated=$((unmitigated + 1))
  [ "${f[$((an - 1))]}" = 0 ] || fail "$id: an NMAC with avoidance (min range ${f[$((ar - 1))]} m)"
  [ "${f[$((ao - 1))]}" = ok ] || fail "$id: outcome ${f[$((ao - 1))]}"
  awk -v c="${f[$((ac - 1))]}" 'BEGIN { exit !(c >= 50.0) }' || fail "$id: terrain clearance ${f[$((ac - 1))]} m < 50 m"
  echo "ok: $id, min range ${f[$((ar - 1))]} m with avoidance"
done <<<"$rows"
[ "$unmitigated" -ge 1 ] || fail "mission $mission: no NMAC without avoidance (the encounter is not the one drawn)"
grep -q -- "$event" "$work/replay/events.csv" || fail "no line matching '$event' in events.csv"
exit 0
