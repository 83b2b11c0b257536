#!/usr/bin/env bash
# tests/robustness/campaign_shards.sh CAMPAIGN MERGE_PY WORKDIR ARGS... — the campaign's sharding
# and replay contract: (1) one run of the campaign; (2) the same campaign as 2 shards run through
# GNU parallel, merged by scripts/campaign_merge.py; the merged campaign.csv and summary.json equal
# the single run's byte for byte apart from the wall-clock columns (solve_ms_p50, solve_ms_p99,
# wall_s), and shard 1 alone is refused naming shard 2; (3) --replay of one mission reproduces its
# row; (4) the rows and the summary name the controller flown. Without `parallel` the test skips with a line, except under CI=true where it fails.
set -u
prog=$1 merge=$2 work=$3
shift 3
fail() { echo "FAIL: $*"; exit 1; }
if ! command -v parallel >/dev/null 2>&1; then
  [ "${CI:-}" = "true" ] && fail "GNU parallel is not installed (scripts/deps.sh installs it) and CI=true"
  echo "skipped: GNU parallel is not installed (apt-get install parallel, or scripts/deps.sh)"
  exit 0
fi
rm -rf "$work"
mkdir -p "$work"
"$prog" "$@" --out "$work/single" >"$work/single.log" 2>&1 || fail "single run: $(cat "$work/single.log")"
parallel --will-cite --halt now,fail=1 "$prog" "$@" --threads 1 --shard {}/2 --out "$work/shard-{}" \
  ::: 1 2 >"$work/parallel.log" 2>&1 || fail "shards: $(cat "$work/parallel.log")"
/usr/bin/python3 "$merge" --out "$work/merged" "$work/shard-1" "$work/shard-2" || fail "merge failed"
# An incomplete set (shard 2 absent, as after a failed or cancelled task) is refused, naming shard 2,
# and leaves no output.
/usr/bin/python3 "$merge" --out "$work/half" "$work/shard-1" "$work/no-such-shard" >"$work/half.log" 2>&1 &&
  fail "the merge accepted shard 1 of 2 alone"
grep -q 'shard 2 of 2 missing' "$work/half.log" || fail "the refusal does not name shard 2: $(cat "$work/half.log")"
[ -e "$work/half" ] && fail "the refused merge left $work/half behind"
# Wall-clock columns 10-12 (solve_ms_p50, solve_ms_p99, wall_s) differ from run to run.
strip() { cut -d, -f1-9,13- "$1"; }
cmp -s <(strip "$work/single/campaign.csv") <(strip "$work/merged/campaign.csv") ||
  fail "merged campaign.csv differs from the single run's: $(diff <(strip "$work/single/campaign.csv") <(strip "$work/merged/campaign.csv") | head -5)"
cmp -s "$work/single/summary.json" "$work/merged/summary.json" ||
  fail "merged summary.json differs: $(diff "$work/single/summary.json" "$work/merged/summary.json" | head -10)"
rows=$(($(wc -l <"$work/single/campaign.csv") - 1))
[ "$rows" -ge 2 ] || fail "only $rows rows"
# Every row and the summary name the controller asked (--controller, default nmpc), and whether the
# drawn obstacle was flown (--no-obstacle: not).
want_ctl=nmpc want_obs=1
for ((i = 1; i <= $#; ++i)); do
  [ "${!i}" = --controller ] && { j=$((i + 1)); want_ctl=${!j}; }
  [ "${!i}" = --no-obstacle ] && want_obs=0
done
got=$(tail -n +2 "$work/single/campaign.csv" | cut -d, -f27,28 | sort -u)
[ "$got" = "$want_ctl,$want_obs" ] || fail "the rows' controller,obstacle_flown are '$got', expected $want_ctl,$want_obs"
grep -q "\"controller\": \"$want_ctl\"" "$work/single/summary.json" || fail "summary.json does not name $want_ctl"
# The shards are a real split: each holds some rows, not all.
for s in 1 2; do
  n=$(($(wc -l <"$work/shard-$s/campaign.csv") - 1))
  [ "$n" -ge 1 ] && [ "$n" -lt "$rows" ] || fail "shard $s holds $n of $rows rows"
done
# A different campaign seed gives other draws (the comparison above can fail).
"$prog" "$@" --seed 99 --out "$work/other" >/dev/null 2>&1 || fail "seed 99 run"
cmp -s <(strip "$work/single/campaign.csv") <(strip "$work/other/campaign.csv") && fail "seed 99 gives the same rows"
# The replay of the last mission reproduces its row.
last=$((rows - 1))
"$prog" "$@" --replay "$last" --out "$work/replay" >"$work/replay.log" 2>&1 || fail "replay: $(cat "$work/replay.log")"
for f in trajectory.csv events.csv path.csv path_dense.csv terrain.csv obstacles.csv summary.json; do
  [ -s "$work/replay/$f" ] || fail "replay wrote no $f"
done
want=$(sed -n "$((last + 2))p" "$work/single/campaign.csv" | cut -d, -f1-9,13-)
got=$(tail -1 "$work/replay.log" | cut -d, -f1-9,13-)
[ "$want" = "$got" ] || fail "replay row differs: campaign '$want', replay '$got'"
echo "ok: $rows missions, 2 shards merged == single run; replay of mission $last reproduces its row"
