#!/usr/bin/env bash
# tests/robustness/campaign_encounters.sh CAMPAIGN MERGE_PY WORKDIR PART ARGS... — the encounter
# campaign (campaign --encounters) on a tiny scale, in two parts (two ctests: only the threaded
# part is worth running under ThreadSanitizer, the rest is single-threaded logic):
# PART threads: (1) 1 and 2 threads write the same encounters.csv (the wall_s column aside) and
# summary.json.
# PART shards: (2) two shards merged by scripts/campaign_merge.py equal the single run (run one
# after the other: no GNU parallel needed); (3) with every CPA offset 0 (--cpa-offset-max-m 0)
# the unmitigated rows are NMACs: the drawn encounters are real collision courses, so the
# campaign can tell avoidance from luck.
set -u
prog=$1 merge=$2 work=$3 part=$4
shift 4
fail() { echo "FAIL: $*"; exit 1; }
case $part in threads) threads="1 2" ;; shards) threads=1 ;; *) fail "PART must be threads or shards, got '$part'" ;; esac
rm -rf "$work"
mkdir -p "$work"
for t in $threads; do
  "$prog" --encounters "$@" --threads "$t" --out "$work/threads-$t" >"$work/threads-$t.log" 2>&1 ||
    fail "run on $t threads: $(cat "$work/threads-$t.log")"
done
strip() { sed 's/,[^,]*$//' "$1"; } # the last column, wall_s, is wall-clock time
rows=$(($(wc -l <"$work/threads-1/encounters.csv") - 1))
[ "$rows" -ge 2 ] || fail "only $rows encounter rows"
if [ "$part" = threads ]; then
cmp -s <(strip "$work/threads-1/encounters.csv") <(strip "$work/threads-2/encounters.csv") ||
  fail "encounters.csv differs between 1 and 2 threads: $(diff <(strip "$work/threads-1/encounters.csv") <(strip "$work/threads-2/encounters.csv") | head -5)"
cmp -s "$work/threads-1/summary.json" "$work/threads-2/summary.json" ||
  fail "summary.json differs between 1 and 2 threads: $(diff "$work/threads-1/summary.json" "$work/threads-2/summary.json" | head -10)"
echo "ok: $rows encounters, the same on 1 and 2 threads"
exit 0
fi
for s in 1 2; do
  "$prog" --encounters "$@" --threads 1 --shard "$s/2" --out "$work/shard-$s" >"$work/shard-$s.log" 2>&1 ||
    fail "shard $s: $(cat "$work/shard-$s.log")"
done
/usr/bin/python3 "$merge" --out "$work/merged" "$work/shard-1" "$work/shard-2" >"$work/merge.log" 2>&1 ||
  fail "merge: $(cat "$work/merge.log")"
cmp -s <(strip "$work/threads-1/encounters.csv") <(strip "$work/merged/encounters.csv") ||
  fail "merged encounters.csv differs from the single run's"
cmp -s "$work/threads-1/summary.json" "$work/merged/summary.json" ||
  fail "merged summary.json differs: $(diff "$work/threads-1/summary.json" "$work/merged/summary.json" | head -10)"
# CPA offset 0: the unmitigated flights (off_nmac, column 25) are NMACs, at least 2 in 3.
"$prog" --encounters "$@" --cpa-offset-max-m 0 --threads 1 --out "$work/offset0" >"$work/offset0.log" 2>&1 ||
  fail "offset 0 run: $(cat "$work/offset0.log")"
n0=$(($(wc -l <"$work/offset0/encounters.csv") - 1))
nmac0=$(tail -n +2 "$work/offset0/encounters.csv" | cut -d, -f25 | grep -c '^1$')
[ "$n0" -ge 2 ] && [ $((3 * nmac0)) -ge $((2 * n0)) ] ||
  fail "CPA offset 0: only $nmac0 of $n0 unmitigated encounters are NMACs"
# Every unmitigated NMAC has its entry time, and its warning is that time less the first estimate's
# (columns 25 off_nmac, 31 first_estimate_t_s, 33 off_nmac_entry_t_s, 34 warning_s); the summary's
# warning bins hold every unmitigated NMAC once.
bad=$(tail -n +2 "$work/offset0/encounters.csv" | awk -F, '$25 == 1 && ($33 == "nan" || ($31 != "nan" && ($34 - ($33 - $31) > 0.002 || $34 - ($33 - $31) < -0.002))) { print NR": "$0 }' | head -3)
[ -z "$bad" ] || fail "CPA offset 0: an NMAC row without its entry time or with a wrong warning: $bad"
binned=$(/usr/bin/python3 -c 'import json,sys; w=json.load(open(sys.argv[1]))["nmac_by_warning_s"]; print(sum(b["unmitigated_nmac"] for b in w["bins"]) + w["never_estimated"]["unmitigated_nmac"])' "$work/offset0/summary.json")
[ "$binned" = "$nmac0" ] || fail "CPA offset 0: the warning bins hold $binned unmitigated NMACs, the rows $nmac0"
echo "ok: $rows encounters, merged from 2 shards the same as one run; CPA offset 0 unmitigated: $nmac0/$n0 NMAC"
