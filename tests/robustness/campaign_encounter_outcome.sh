#!/usr/bin/env bash
# tests/robustness/campaign_encounter_outcome.sh CAMPAIGN WORKDIR MISSION OUTCOME ARGS... — one drawn
# encounter mission replayed (campaign --encounters --replay MISSION ARGS...) ends with avoidance in
# OUTCOME (the avoid_outcome column, found by name): a control that a rule switched off by ARGS is
# what changes the flight.
set -u
prog=$1 work=$2 mission=$3 outcome=$4
shift 4
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work"
mkdir -p "$work"
"$prog" --encounters "$@" --threads 1 --replay "$mission" --out "$work/replay" >"$work/replay.log" 2>&1 ||
  fail "replay of mission $mission: $(cat "$work/replay.log")"
header=$(grep -m1 '^mission,' "$work/replay.log") || fail "no encounter header in the replay's output"
ao=$(echo "$header" | tr ',' '\n' | grep -nx avoid_outcome | cut -d: -f1)
[ -n "$ao" ] || fail "no avoid_outcome column in: $header"
got=$(grep "^$mission," "$work/replay.log" | cut -d, -f"$ao" | sort -u | tr '\n' ' ')
[ -n "$got" ] || fail "no encounter row of mission $mission"
echo " $got" | grep -q " $outcome " || fail "mission $mission: outcomes '$got', none is '$outcome'"
echo "ok: mission $mission with avoidance: $got"
