#!/usr/bin/env bash
# tests/robustness/campaign_slurm.sh CAMPAIGN MERGE_PY DOC SLURM_LOCAL WORK ARGS... — the Slurm
# recipe of docs/campaign.md, run: the campaign.sbatch block is extracted from DOC (between its
# markers) and submitted as an array job to a one-node Slurm cluster (SLURM_LOCAL,
# scripts/slurm_local.sh), the campaign being ARGS in 4 shards:
#   (1) the array's merge (MERGE_PY) equals a single run byte for byte apart from the wall-clock
#       columns (solve_ms_p50, solve_ms_p99, wall_s), as the GNU parallel test checks;
#   (2) in a second array, shard 2 fails (a file stands where its folder goes) and shard 3 is
#       cancelled (scancel JOB_3): Slurm reports both by index, the merge refuses the set naming
#       shards 2,3 and writes nothing; a rerun of only those (sbatch --array=2,3) completes it, and
#       the merge equals the single run.
# Exit 77 (skipped, one line) where Slurm cannot run (not installed, not root) or its daemons do not
# start; under CI=true the latter fails. The wall times (single run, array) are printed, not judged.
set -u
prog=$1 merge=$2 doc=$3 slurm_local=$4 work=$5
shift 5
fail() { echo "FAIL: $*"; exit 1; }
shards=4

if [ "${MMS_SLURM_TEST_ON_CLUSTER:-}" != 1 ]; then
  # --- Outside: bring the cluster up around this same script.
  rm -rf "$work"
  mkdir -p "$work"
  MMS_SLURM_TEST_ON_CLUSTER=1 bash "$slurm_local" bash "$0" "$prog" "$merge" "$doc" "$slurm_local" "$work" "$@" \
    2>"$work/slurm_local.log"
  rc=$?
  case $rc in
    77) echo "skipped: $(grep -m1 'skipped:' "$work/slurm_local.log" | sed 's/.*skipped: //')"; exit 77 ;;
    78)
      if [ "${CI:-}" = true ]; then
        cat "$work/slurm_local.log"
        fail "the Slurm packages are installed but the one-node cluster did not start, and CI=true"
      fi
      echo "skipped: the Slurm daemons did not start here ($(grep -m1 'slurm_local.sh: ' "$work/slurm_local.log" | sed 's/^slurm_local.sh: //'); log: $work/slurm_local.log)"
      exit 77 ;;
    0) exit 0 ;;
    *) tail -n 20 "$work/slurm_local.log"; exit "$rc" ;;
  esac
fi

# --- Inside: SLURM_CONF points at the cluster.
cd "$work" || fail "cannot enter $work"
awk '/<!-- campaign.sbatch: begin/ { on = 1; next } /<!-- campaign.sbatch: end/ { on = 0 }
     on && !/^```/' "$doc" >campaign.sbatch
grep -q '^#SBATCH --array' campaign.sbatch && grep -q '^srun ' campaign.sbatch ||
  fail "no campaign.sbatch block (an #SBATCH --array line and an srun line) between the markers in $doc"
mkdir -p runs/logs

# The same campaign in one process.
# (wall times in microseconds: bash's EPOCHREALTIME)
now_us() { echo "${EPOCHREALTIME/./}"; }
t0=$(now_us)
"$prog" "$@" --threads 1 --out single >single.log 2>&1 || fail "single run: $(cat single.log)"
single_us=$(($(now_us) - t0))
rows=$(($(wc -l <single/campaign.csv) - 1))
[ "$rows" -ge "$shards" ] || fail "the single run flew $rows missions: fewer than the $shards shards"

# submit OUT ARRAY CAMPAIGN_ARGS...: the recipe as an array job (with the sbatch options in
# sbatch_opts); prints the job id.
submit() {
  local out=$1 array=$2
  shift 2
  CAMPAIGN=$prog CAMPAIGN_ARGS="$*" SHARDS=$shards OUT=$out \
    sbatch --parsable --array="$array" --cpus-per-task=1 --time=00:10:00 "${sbatch_opts[@]}" campaign.sbatch
}
# wait_array JOB SECONDS INDEX...: waits until the array has left the queue (cancelled at the
# deadline), then writes "INDEX STATE" for each index to JOB.states (NONE: Slurm has no record, as
# for a task cancelled before it ran). True only if every index COMPLETED.
wait_array() {
  local job=$1 deadline=$(($(date +%s) + $2)) i state bad=0
  shift 2
  while [ -n "$(squeue -h -j "$job" -o %i 2>/dev/null)" ]; do
    if [ "$(date +%s)" -ge "$deadline" ]; then
      scancel "$job"
      fail "array job $job still queued or running after the deadline: $(squeue -h -j "$job" -o '%i %T' | tr '\n' ';')"
    fi
    sleep 0.5
  done
  scontrol -o show job "$job" >"$job.scontrol" 2>&1
  : >"$job.states"
  for i in "$@"; do
    state=$(grep -oE "ArrayTaskId=$i JobName=.* JobState=[A-Z_]+" "$job.scontrol" | sed 's/.*JobState=//')
    echo "$i ${state:-NONE}" >>"$job.states"
    [ "${state:-NONE}" = COMPLETED ] || bad=1
  done
  [ "$bad" -eq 0 ]
}
# Wall-clock columns 10-12 (solve_ms_p50, solve_ms_p99, wall_s) differ from run to run.
strip() { cut -d, -f1-9,13- "$1"; }
same_as_single() { # DIR LABEL
  cmp -s <(strip single/campaign.csv) <(strip "$1/campaign.csv") ||
    fail "$2: campaign.csv differs from the single run's: $(diff <(strip single/campaign.csv) <(strip "$1/campaign.csv") | head -5)"
  cmp -s single/summary.json "$1/summary.json" ||
    fail "$2: summary.json differs from the single run's: $(diff single/summary.json "$1/summary.json" | head -10)"
}
indices=$(seq 1 $shards)

# (1) The whole array.
sbatch_opts=()
t0=$(now_us)
job=$(submit runs/a "1-$shards" "$@") || fail "sbatch refused the recipe"
# shellcheck disable=SC2086
wait_array "$job" 240 $indices || fail "array job $job: not every task completed ($(tr '\n' ' ' <"$job.states"); logs in $work/runs/logs)"
array_us=$(($(now_us) - t0))
for i in $indices; do
  n=$(($(wc -l <"runs/a/shard-$i/campaign.csv") - 1))
  [ "$n" -ge 1 ] && [ "$n" -lt "$rows" ] || fail "shard $i holds $n of $rows rows: not a real split"
done
/usr/bin/python3 "$merge" --out runs/a/all runs/a/shard-* >merge-a.log 2>&1 || fail "merge of the array: $(cat merge-a.log)"
same_as_single runs/a/all "the array's merge"

# (2) Shard 2 fails, shard 3 is cancelled; the merge names them; a rerun of only those completes it.
mkdir -p runs/b
: >runs/b/shard-2  # a file where shard 2's folder goes: the campaign cannot write there, exit 2
sbatch_opts=(--hold)  # held, so shard 3 is cancelled before it can finish, whatever the machine's speed
job=$(submit runs/b "1-$shards" "$@") || fail "sbatch refused the recipe (held)"
scancel "${job}_3" || fail "scancel ${job}_3"
scontrol release "$job" || fail "scontrol release $job"
# shellcheck disable=SC2086
wait_array "$job" 240 $indices && fail "array job $job: every task completed though shard 2 could not write and shard 3 was cancelled"
# (a task cancelled while pending may leave no record: NONE)
[[ "$(tr '\n' ' ' <"$job.states")" =~ ^"1 COMPLETED 2 FAILED 3 "(CANCELLED|NONE)" 4 COMPLETED "$ ]] ||
  fail "array job $job: tasks ended as '$(tr '\n' ' ' <"$job.states")', expected 1 and 4 COMPLETED, 2 FAILED, 3 CANCELLED"
if /usr/bin/python3 "$merge" --out runs/b/all runs/b/shard-* >merge-b.log 2>&1; then
  fail "the merge accepted an incomplete set (shards 2 and 3 missing): $(cat merge-b.log)"
fi
grep -q "shards 2,3 of $shards missing" merge-b.log && grep -q 'sbatch --array=2,3' merge-b.log ||
  fail "the merge's refusal does not name shards 2,3: $(cat merge-b.log)"
[ -e runs/b/all ] && fail "the refused merge left runs/b/all behind"
rm runs/b/shard-2
sbatch_opts=()
job=$(submit runs/b 2,3 "$@") || fail "sbatch refused the rerun"
wait_array "$job" 240 2 3 || fail "rerun job $job: $(tr '\n' ' ' <"$job.states")"
/usr/bin/python3 "$merge" --out runs/b/all runs/b/shard-* >merge-b2.log 2>&1 || fail "merge after the rerun: $(cat merge-b2.log)"
same_as_single runs/b/all "the merge after rerunning shards 2,3"

printf 'ok: %d missions as a %d-task Slurm array (the recipe of %s) merged == one run; shard 2 failed and 3 cancelled: reported by index, the merge refused naming 2,3, their rerun alone completed it == one run (wall: single %d ms, array %d ms)\n' \
  "$rows" "$shards" "${doc##*/}" $((single_us / 1000)) $((array_us / 1000))
