#!/usr/bin/env bash
# tests/robustness/campaign_threads.sh CAMPAIGN WORKDIR ARGS... — the campaign's missions run in
# parallel on a thread pool, and its results must not depend on that: the same campaign on 1 and
# on 2 threads writes the same campaign.csv (wall-clock columns aside) and the same summary.json.
# The TSan stage of scripts/test.sh runs this too, so a race between missions fails there.
set -u
prog=$1 work=$2
shift 2
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work"
mkdir -p "$work"
for t in 1 2; do
  "$prog" "$@" --threads "$t" --out "$work/threads-$t" >"$work/threads-$t.log" 2>&1 ||
    fail "run on $t threads: $(cat "$work/threads-$t.log")"
done
# Wall-clock columns 10-12 (solve_ms_p50, solve_ms_p99, wall_s) differ from run to run.
strip() { cut -d, -f1-9,13- "$1"; }
rows=$(($(wc -l <"$work/threads-1/campaign.csv") - 1))
[ "$rows" -ge 2 ] || fail "only $rows rows: on one thread there is nothing to race"
cmp -s <(strip "$work/threads-1/campaign.csv") <(strip "$work/threads-2/campaign.csv") ||
  fail "campaign.csv differs between 1 and 2 threads: $(diff <(strip "$work/threads-1/campaign.csv") <(strip "$work/threads-2/campaign.csv") | head -5)"
cmp -s "$work/threads-1/summary.json" "$work/threads-2/summary.json" ||
  fail "summary.json differs between 1 and 2 threads: $(diff "$work/threads-1/summary.json" "$work/threads-2/summary.json" | head -10)"
echo "ok: $rows missions, the same rows and summary on 1 and 2 threads"
