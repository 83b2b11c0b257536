#!/usr/bin/env bash
# scripts/test.sh — the whole test suite, as CI runs it: installs what is missing, then
#   1. release build (g++, -Werror) + ctest
#   1b. slurm: the campaign's Slurm recipe on a one-node Slurm cluster (the release build's
#      campaign program, scripts/slurm_local.sh; its ctest skips where Slurm cannot start)
#   2. ASan+UBSan build + ctest
#   3. clang++ build (-Werror) + ctest: the tests and the mission program (the cross-compiler
#      replay), its test_dynamics at -march=native (the batch lanes at this CPU's width, 8 under
#      AVX-512; the g++ builds test the 2-lane SSE2 form)
#   3b. TSan build of the threaded tests + ctest
#   4. libFuzzer targets, MMS_FUZZ_SECONDS each (30), one after the other
#   5. consumer checks: find_package(mms) against an installed prefix, and add_subdirectory(mms)
# The trees are configured, then one pool of MMS_JOBS slots (default the core count) runs the
# builds (two trees side by side: MMS_BUILD_LANES, default 2, each at -j MMS_JOBS/lanes; 1 builds
# them one after the other at -j MMS_JOBS), each stage's tests in ctest -j1 shards as soon as its
# tree is built, the fuzz stage and the consumer checks: the cores stay busy to the end
# (docs/testing.md, "The schedule").
# A ctest entry that passed before is not run again while nothing it depends on changed
# (scripts/test_cache.py: a Catch2 case its own file, the other test files' namespace-scope
# surface, the other C++ files and its program's build; any other entry its programs' and
# scripts' content; the checkout's other files, the shared data, the environment); each stage
# says how many it ran and reused. The fuzzers and the consumer checks are reused alike while
# their programs, corpora, installed files and sources are unchanged. `--all` (or
# MMS_TEST_CACHE=0) runs every test. A fresh build tree (CI's clean clone) runs everything.
# Then a table of each stage's build and test times (the stages overlap: it says when each ran)
# and the ten slowest compiles of this run (from each build folder's .ninja_log). `--stage NAME`
# (repeatable, or a comma list) runs only those stages: release, slurm, asan, clang, tsan, fuzz,
# consumers.
# Ends with one line "test.sh: N passed, M failed". Exit 0 only if everything passed.

# The pool's tasks are subshells with their own counts and `jobs` (read back through files):
# shellcheck disable=SC2030,SC2031
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

all_stages="release slurm asan clang tsan fuzz consumers"
stages=""
while [ $# -gt 0 ]; do
  case $1 in
    --stage|--stage=*)
      if [ "$1" = --stage ]; then
        [ $# -ge 2 ] || { echo "test.sh: --stage needs a name ($all_stages)" >&2; exit 2; }
        list=$2; shift
      else
        list=${1#--stage=}
      fi
      for st in ${list//,/ }; do
        [[ " $all_stages " == *" $st "* ]] || { echo "test.sh: unknown stage '$st' (stages: $all_stages)" >&2; exit 2; }
        stages+=" $st"
      done
      [ -n "$list" ] || { echo "test.sh: --stage needs a name ($all_stages)" >&2; exit 2; } ;;
    --all) export MMS_TEST_CACHE=0 ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) echo "test.sh: unknown argument '$1' (--stage NAME, --all, --help)" >&2; exit 2 ;;
  esac
  shift
done
stages=${stages:-$all_stages}
want() { [[ " $stages " == *" $1 "* ]]; }

. scripts/deps.sh
# shellcheck disable=SC2086
mms_need_packages $MMS_PKGS_TEST_JOB

jobs=${MMS_JOBS:-$(nproc)}
lanes=${MMS_BUILD_LANES:-2}
[[ "$lanes" =~ ^[1-9][0-9]*$ ]] || { echo "test.sh: MMS_BUILD_LANES must be a whole number >= 1, got '$lanes'" >&2; exit 2; }
# ccache (CMake uses it when found): paths relative to the checkout, so a fresh clone elsewhere
# (as CI makes) reuses the objects of an earlier build of the same sources.
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=true
command -v ccache >/dev/null 2>&1 && ccache -z >/dev/null
fuzz_seconds=${MMS_FUZZ_SECONDS:-30}
logs=build/logs
mkdir -p "$logs"
passed=0
failed=0
t0=$(date +%s)
stage_times=()  # "name build-seconds first-test-second last-test-second slot-seconds"
declare -A build_secs=() # preset -> wall seconds of its tree's configure + build
ninja_marks=()  # "build-dir lines": .ninja_log length before this run's build there

# mark_ninja DIR: remember how long DIR/.ninja_log is, so only this run's compiles are ranked.
# A tree already marked (the slurm stage builds in the release tree) keeps its first mark: marked
# twice, its compiles would be ranked twice.
mark_ninja() {
  local m
  for m in "${ninja_marks[@]}"; do [ "${m% *}" = "$1" ] && return 0; done
  ninja_marks+=("$1 $( [ -f "$1/.ninja_log" ] && wc -l <"$1/.ninja_log" || echo 0)")
}

# The closing report (before the last line): stage times and this run's ten slowest compiles.
report() {
  local e
  if [ ${#stage_times[@]} -gt 0 ]; then
    echo "== stage times on the pool of $jobs slots (build: configure + build of the stage's tree, ${build_lanes_used:-1} tree(s) at a time, the builds' last end at ${build_wall:-0} s; test: the wall from the stage's first test to its last, overlapping other stages' builds and tests, from-to in seconds of the pool, and its slot-seconds: the sum of its shards' walls)"
    printf '   %-10s %7s %7s %13s %9s\n' stage build test from-to slot-s
    local name b t0 t1 s
    for e in "${stage_times[@]}"; do
      read -r name b t0 t1 s <<<"$e"
      printf '   %-10s %5d s %5d s %6d-%-6d %7d s\n' "$name" "$b" "$((t1 - t0))" "$t0" "$t1" "$s"
    done
  fi
  local m dir lines
  for m in "${ninja_marks[@]}"; do
    read -r dir lines <<<"$m"
    [ -f "$dir/.ninja_log" ] || continue
    # v5 lines: start_ms end_ms mtime output hash; a rebuilt output appears again, keep the last.
    tail -n +"$((lines + 1))" "$dir/.ninja_log" | awk -v d="$dir" -F'\t' \
      'NF >= 4 && $4 ~ /\.o$/ { t[$4] = $2 - $1 } END { for (o in t) printf "%d\t%s\t%s\n", t[o], d, o }'
  done | sort -rn | awk 'NR <= 10' >"$logs/slowest-compiles.txt" # not head: its early exit is SIGPIPE to sort, fatal under pipefail
  if [ -s "$logs/slowest-compiles.txt" ]; then
    echo "== ten slowest compiles of this run (.ninja_log)"
    awk -F'\t' '{ d = $2; sub(/^.*\//, "", d); o = $3; sub(/^.*CMakeFiles\//, "", o); sub(/\.dir\//, ": ", o)
                  printf "   %6.1f s  %-16s %s\n", $1 / 1000, d, o }' \
      "$logs/slowest-compiles.txt"
  fi
}

# run_quiet LOG CMD... : output to LOG; on failure show its tail and stop.
run_quiet() {
  local log=$1; shift
  if ! "$@" >"$log" 2>&1; then
    tail -n 60 "$log"
    echo "test.sh: FAILED: $* (log: $log)"
    report
    echo "test.sh: $passed passed, $((failed + 1)) failed"
    exit 1
  fi
}

# The schedule: one pool of `jobs` slots (MMS_JOBS, default the core count) for the whole run.
# Its tasks, started in this order as soon as what each needs is done and a slot is free:
#   the trees' builds, the longest cold builds first (asan, release, clang, tsan, fuzz), each at
#   -j jobs/lanes on that many slots (MMS_BUILD_LANES, default 2: two trees at -j1 side by side);
#   each stage's tests, planned when its tree is built, in shards of one `ctest -j1` each (two,
#   the longest tests first, scripts/test_shards.py), the longest stages' first (asan, tsan,
#   release, clang);
#   the fuzz stage (its fuzzers one after the other, on one slot), the consumer checks, slurm.
# So a tree's tests run while another tree still builds, and the fuzzers and the short stages
# fill the cores the last build or the last long test leaves idle (the stages one after the
# other at ctest -j2 left one core idle at every stage's tail, in the build's and the fuzzers').
# At most `jobs` tasks of one slot at a time, as many processes as the old ctest -j2 ran.
# The first ready task waits for its slots (no backfill), so MMS_BUILD_LANES=1 builds the trees
# one after the other at -j jobs before any test. Each stage prints its summary when its last
# shard ends; a failed build stops the pool (the running tasks end) and the run.
declare -A task_slots=() task_need=() task_t0=() task_secs=() done_keys=() running=()
declare -A stage_first=() stage_last=() stage_slot_secs=() stage_shards=() stage_left=() stage_reused=()
declare -A stage_tree=() # stage -> its tree's configure preset
queue=()
pool_t0=$(date +%s)
build_failed=0

# add_task ID SLOTS NEED: queued in priority order; NEED is a key of done_keys ("" for none).
add_task() { queue+=("$1"); task_slots[$1]=$2; task_need[$1]=$3; }
# replace_task ID NEW...: the NEW tasks (their slots and needs set) in ID's place in the queue.
replace_task() {
  local q=() id old=$1; shift
  for id in "${queue[@]}"; do if [ "$id" = "$old" ]; then q+=("$@"); else q+=("$id"); fi; done
  queue=("${q[@]}")
}
drop_task() { local q=() id; for id in "${queue[@]}"; do [ "$id" = "$1" ] || q+=("$id"); done; queue=("${q[@]}"); }
since() { echo $(( $(date +%s) - pool_t0 )); }

# ctest_plan STAGE: after its tree is built, which of the stage's tests run (scripts/test_cache.py)
# and their shards (scripts/test_shards.py); no test to run finishes the stage here.
ctest_plan() {
  local preset=$1 tree="build/${stage_tree[$1]}" planned total_sel to_run numbers reused k=0 shard
  rm -f "$logs/$preset"-ctest-*.log "$logs/$preset"-ctest-*.xml
  if ! planned=$(python3 scripts/test_cache.py plan --root "$root" --tree "$tree" --preset "$preset"); then
    echo "test.sh: FAILED: scripts/test_cache.py plan for $preset"; failed=$((failed + 1))
    drop_task "shard:$preset:1"; drop_task "shard:$preset:2"; return 0
  fi
  read -r _ total_sel to_run numbers <<<"$planned"
  reused=$((total_sel - to_run)); stage_reused[$preset]=$reused
  echo "== $preset: ctest: $to_run to run, $reused reused from their passing run with the same inputs"
  if [ "$to_run" -eq 0 ]; then
    drop_task "shard:$preset:1"; drop_task "shard:$preset:2"
    echo "no test to run: all $total_sel reused" >"$logs/$preset-ctest.log"
    if [ "$total_sel" -eq 0 ]; then
      failed=$((failed + 1)); echo "test.sh: $preset has no tests"
    else
      passed=$((passed + reused))
    fi
    stage_first[$preset]=$(since); stage_last[$preset]=${stage_first[$preset]}; stage_slot_secs[$preset]=0
    return 0
  fi
  # the previous run's JUnit file (a warm run's) holds the measured times of the tests that ran
  while read -r shard; do
    k=$((k + 1)); echo "$shard" >"$logs/$preset-ctest-$k.numbers"
  done < <(python3 scripts/test_shards.py split --root "$root" --preset "$preset" --numbers "$numbers" \
             --shards "$( [ "$preset" = slurm ] && echo 1 || echo 2 )" --junit "$logs/$preset-ctest.xml")
  [ "$k" -ge 1 ] || { echo "test.sh: FAILED: scripts/test_shards.py split for $preset"; failed=$((failed + 1)); k=0; }
  [ "$k" -ge 2 ] || drop_task "shard:$preset:2"
  [ "$k" -ge 1 ] || drop_task "shard:$preset:1"
  stage_shards[$preset]=$k; stage_left[$preset]=$k; stage_slot_secs[$preset]=0
  [ "$k" -ge 1 ] && done_keys[planned:$preset]=1
  return 0
}

# ctest_finish STAGE: its shards ended: one log and one JUnit file for the stage, the test cache
# updated, the summary printed (as the one ctest -j2 of a stage printed it).
ctest_finish() {
  local preset=$1 tree="build/${stage_tree[$1]}" log="$logs/$1-ctest.log" junit="$root/$logs/$1-ctest.xml"
  local k total=0 fails=0 t f rc=0 reused=${stage_reused[$1]} shard_logs=()
  : >"$log"
  for ((k = 1; k <= stage_shards[$preset]; k++)); do
    shard_logs+=("$logs/$preset-ctest-$k.log")
    [ "$(cat "$logs/$preset-ctest-$k.rc" 2>/dev/null)" = 0 ] || rc=1
    t=$(sed -n 's/.*tests failed out of \([0-9]*\).*/\1/p' "$logs/$preset-ctest-$k.log" | tail -n 1)
    f=$(sed -n 's/.* \([0-9]*\) tests failed out of.*/\1/p' "$logs/$preset-ctest-$k.log" | tail -n 1)
    [ -n "$t" ] || rc=1
    total=$((total + ${t:-0})); fails=$((fails + ${f:-0}))
    { echo "=== shard $k of ${stage_shards[$preset]}: ctest --preset $preset -j 1 -I 0,0,0,$(cat "$logs/$preset-ctest-$k.numbers")"
      cat "$logs/$preset-ctest-$k.log"; } >>"$log"
  done
  python3 scripts/test_shards.py merge "$junit" "${shard_logs[@]/%.log/.xml}" &&
    python3 scripts/test_cache.py record --root "$root" --tree "$tree" --preset "$preset" --junit "$junit" ||
    echo "test.sh: $preset: the test cache was not updated (the next run runs these tests again)"
  if [ "$rc" -ne 0 ] || [ "$total" -eq 0 ]; then
    grep -E 'Failed|\*\*\*|Not Run|No tests' "$log" | head -n 40 || true
    for k in "${shard_logs[@]}"; do tail -n 5 "$k"; done
    failed=$((failed + (fails > 0 ? fails : 1)))
    passed=$((passed + total - fails + reused))
    echo "test.sh: $preset tests FAILED (log: $log)"
  else
    passed=$((passed + total + reused))
    echo "   $preset: $total run, $reused reused from the passing run of the same inputs; $(( (total - fails) * 100 / total ))% tests passed, $fails tests failed out of $total (${stage_shards[$preset]} shard(s) at ctest -j1)"
    # A skipped test says so on one line (ctest does not show why: ctest -V -R NAME does).
    sed -n 's/^[[:space:]]*[0-9]* - \(.*\) (Skipped)$/   skipped: \1/p' "$log"
  fi
  for ((k = 1; k <= stage_shards[$preset]; k++)); do
    rm -f "$logs/$preset-ctest-$k.rc" "$logs/$preset-ctest-$k.numbers"
  done
  return 0
}

# start_task ID: in the background, its output to its own files.
start_task() {
  local id=$1 kind=${1%%:*} rest=${1#*:} preset k
  task_t0[$id]=$(since)
  case $kind in
    build)
      ( cmake --build --preset "$rest" -j "$lane_jobs" >"$logs/$rest-build.log" 2>&1 ) & ;;
    shard)
      preset=${rest%%:*}; k=${rest#*:}
      [ -n "${stage_first[$preset]:-}" ] || stage_first[$preset]=${task_t0[$id]}
      ( rc=0
        [ "$preset" = tsan ] && export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1"
        # -I 0,0,0,N...: exactly those test numbers (the preset's filters still apply)
        ctest --preset "$preset" -j 1 -I "0,0,0,$(cat "$logs/$preset-ctest-$k.numbers")" \
          --output-junit "$root/$logs/$preset-ctest-$k.xml" >"$logs/$preset-ctest-$k.log" 2>&1 || rc=$?
        echo "$rc" >"$logs/$preset-ctest-$k.rc" ) & ;;
    fuzz)
      [ -n "${stage_first[fuzz]:-}" ] || stage_first[fuzz]=${task_t0[$id]}
      ( fuzz_one "$rest" ) & ;;
    stage) # the consumers: the stage's block on one slot, its counts back through a file
      stage_first[$rest]=${task_t0[$id]}
      # one slot: the consumers' builds at -j1 (the counts are the subshell's own). Their
      # .ninja_log copied out before the subshell's exit removes the prefix, for the report.
      ( passed=0 failed=0; export CMAKE_BUILD_PARALLEL_LEVEL=1; rm -rf "$logs/ninja"
        "stage_$rest"; echo "$passed $failed" >"$logs/$rest.counts"
        for d in "${prefix:-/nonexistent}"/*/; do
          n=$(basename "$d"); [ -f "$d.ninja_log" ] && mkdir -p "$logs/ninja/$n" && cp "$d.ninja_log" "$logs/ninja/$n/"
        done ) >"$logs/$rest-stage.out" 2>&1 & ;;
  esac
  running[$!]=$id
  return 0
}

# finish_task ID RC: what its end makes ready, and what it prints.
finish_task() {
  local id=$1 rc=$2 kind=${1%%:*} rest=${1#*:} secs preset st p f
  secs=$(( $(since) - task_t0[$id] )); task_secs[$id]=$secs
  case $kind in
    build)
      build_secs[$rest]=$(( conf_secs[$rest] + secs ))
      if [ "$rc" -ne 0 ]; then
        tail -n 60 "$logs/$rest-build.log"
        echo "test.sh: FAILED: cmake --build --preset $rest (log: $logs/$rest-build.log)"
        build_failed=$((build_failed + 1)); queue=()
        return 0
      fi
      echo "   $rest: configured in ${conf_secs[$rest]} s, built in $secs s (ended at $(since) s)"
      done_keys[built:$rest]=1
      for st in release slurm asan clang tsan; do
        [ "${stage_build[$st]:-}" = "$rest" ] && ctest_plan "$st"
      done
      [ "$rest" = fuzz ] && want fuzz && fuzz_plan ;;
    fuzz)
      stage_slot_secs[fuzz]=$(( stage_slot_secs[fuzz] + secs )); fuzz_left=$((fuzz_left - 1))
      if [ "$fuzz_left" -eq 0 ]; then stage_last[fuzz]=$(since); fuzz_finish; fi ;;
    shard)
      preset=${rest%%:*}
      stage_slot_secs[$preset]=$(( stage_slot_secs[$preset] + secs ))
      stage_left[$preset]=$(( stage_left[$preset] - 1 ))
      if [ "${stage_left[$preset]}" -eq 0 ]; then
        stage_last[$preset]=$(since); ctest_finish "$preset"
      fi ;;
    stage)
      stage_last[$rest]=$(since); stage_slot_secs[$rest]=$secs
      cat "$logs/$rest-stage.out"
      if read -r p f <"$logs/$rest.counts" 2>/dev/null; then
        passed=$((passed + p)); failed=$((failed + f))
      else
        failed=$((failed + 1)); echo "test.sh: the $rest stage ended early (exit $rc; log: $logs/$rest-stage.out)"
      fi
      rm -f "$logs/$rest.counts"
      for d in "$logs/ninja"/*/; do [ -f "$d.ninja_log" ] && ninja_marks+=("${d%/} 0"); done ;;
  esac
  return 0
}

# run_pool: the queue's tasks until none is left or ready.
run_pool() {
  local id pick pid rc free=$jobs need
  while :; do
    while [ ${#queue[@]} -gt 0 ]; do
      pick=""
      for id in "${queue[@]}"; do
        need=${task_need[$id]}
        if [ -z "$need" ] || [ -n "${done_keys[$need]:-}" ]; then pick=$id; break; fi
      done
      if [ -z "$pick" ] || [ "${task_slots[$pick]}" -gt "$free" ]; then break; fi
      drop_task "$pick"; free=$((free - task_slots[$pick])); start_task "$pick"
    done
    [ ${#running[@]} -gt 0 ] || break
    # the first task found ended (polled: `wait -n` misses a job that ended before it was called,
    # while this loop planned a stage); `wait PID` then gives its saved exit status
    pid=""
    while [ -z "$pid" ]; do
      for id in "${!running[@]}"; do kill -0 "$id" 2>/dev/null || { pid=$id; break; }; done
      [ -n "$pid" ] || sleep 1
    done
    rc=0; wait "$pid" || rc=$?
    id=${running[$pid]}; unset "running[$pid]"
    free=$((free + task_slots[$id]))
    finish_task "$id" "$rc"
  done
}

# Fuzzers: each runs on a scratch copy of its seed corpus for a bounded time, each a task of one
# slot of the pool (a fuzzer is single-threaded), planned when the fuzz tree is built.
fuzz_plan() {
  local fz name ids=()
  fuzz_names=()
  for fz in build/fuzz/tests/fuzz/fuzz_*; do
    [ -x "$fz" ] || continue
    name=$(basename "$fz"); name=${name#fuzz_}
    fuzz_names+=("$name"); ids+=("fuzz:$name"); task_slots[fuzz:$name]=1; task_need[fuzz:$name]=""
  done
  replace_task stage:fuzz "${ids[@]}"
  fuzz_left=${#fuzz_names[@]}; stage_slot_secs[fuzz]=0
  [ "$fuzz_left" -gt 0 ] || { stage_first[fuzz]=$(since); stage_last[fuzz]=${stage_first[fuzz]}; fuzz_finish; }
  return 0
}
# A target whose program (with its libraries), seed corpus, MMS_FUZZ_SECONDS, this script and the
# environment are those of its last clean run is reused (scripts/test_cache.py run); a crash or a
# failure keeps no key and runs next time. `--all` / MMS_TEST_CACHE=0 runs them all.
fuzz_one() { # NAME, in a task's subshell; its outcome ("REUSED" or "RAN <exit code>") to $work.rc
  local name=$1 work=build/fuzz/corpus-work/$1 fz=build/fuzz/tests/fuzz/fuzz_$1
  rm -f "$work.rc"; mkdir -p build/fuzz/corpus-work
  # the scratch copy made only when the target runs
  python3 scripts/test_cache.py run --root "$root" --cache build/fuzz/mms-test-cache-fuzz.json \
    --name "fuzz_$name" --input "$fz" --input "tests/fuzz/corpus/$name" --input scripts/test.sh \
    --value "MMS_FUZZ_SECONDS=$fuzz_seconds" --log "$logs/fuzz-$name.log" -- \
    bash -c 'rm -rf "$1" && mkdir -p "$1" && { [ ! -d "$2" ] || cp -r "$2/." "$1/"; } &&
             exec "$3" -max_total_time="$4" -print_final_stats=1 "$1"' _ \
      "$work" "tests/fuzz/corpus/$name" "$fz" "$fuzz_seconds" >"$work.rc" 2>&1 || true
}
fuzz_finish() {
  echo "== fuzz: ${fuzz_seconds}s per target, ${#fuzz_names[@]} target(s) on the pool's slots"
  local name outcome fuzz_reused=0
  for name in "${fuzz_names[@]}"; do
    outcome=$(cat "build/fuzz/corpus-work/$name.rc" 2>/dev/null || true)
    if [ "$outcome" = REUSED ]; then
      passed=$((passed + 1)); fuzz_reused=$((fuzz_reused + 1))
      echo "   fuzz_$name: reused (program, corpus and MMS_FUZZ_SECONDS those of its last clean run)"
    elif [ "$outcome" = "RAN 0" ]; then
      passed=$((passed + 1))
      echo "   fuzz_$name: $(grep -o 'stat::number_of_executed_units: *[0-9]*' "$logs/fuzz-$name.log" | grep -o '[0-9]*$') runs, no crash"
    else
      failed=$((failed + 1))
      tail -n 40 "$logs/fuzz-$name.log"
      echo "$outcome"
      echo "test.sh: fuzz_$name FAILED (log: $logs/fuzz-$name.log)"
    fi
  done
  echo "   fuzz: $(( ${#fuzz_names[@]} - fuzz_reused )) run, $fuzz_reused reused"
  return 0
}

# Consumers: an installed mms found with find_package, and mms pulled in with add_subdirectory.
stage_consumers() {
  echo "== consumer checks"
  prefix=$(mktemp -d)
  trap 'rm -rf "$prefix"' EXIT
  # Alone (--stage consumers) the release tree may not exist yet: the install needs it configured.
  [ -f build/release/CMakeCache.txt ] || run_quiet "$logs/release-configure.log" cmake --preset release
  run_quiet "$logs/install.log" cmake --install build/release --prefix "$prefix/install"
  run_consumer() {
    local mode=$1
    cmake -S tests/cmake_import -B "$prefix/$mode" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DMMS_CONSUMER_MODE="$mode" -DMMS_SOURCE_DIR="$root" -DCMAKE_PREFIX_PATH="$prefix/install" &&
      mark_ninja "$prefix/$mode" && cmake --build "$prefix/$mode" && "$prefix/$mode/consumer" &&
      ctest --test-dir "$prefix/$mode" --output-on-failure # a user's contract-kit test (kit_test)
  }
  # A check is reused while what it builds from is what its last pass built from: find_package the
  # installed files (by relative path and content) and the consumer's sources, add_subdirectory
  # the checkout's files but the tests' other than the consumer's and the Markdown; both this
  # script and the environment key (the toolchain, the installed packages).
  local consumer_cache=build/release/mms-test-cache-consumers.json inputs rc
  for mode in find_package add_subdirectory; do
    if [ "$mode" = find_package ]; then inputs=(--input "$prefix/install" --input tests/cmake_import)
    else inputs=(--input tests/cmake_import --tracked-except '^tests/(?!cmake_import/)|\.md$'); fi
    if python3 scripts/test_cache.py reusable --root "$root" --cache "$consumer_cache" --name "consumer_$mode" \
         --input scripts/test.sh "${inputs[@]}" >/dev/null; then
      passed=$((passed + 1))
      echo "   $mode: reused (the same inputs as its last pass)"
      continue
    fi
    rc=0; run_consumer "$mode" >"$logs/consumer-$mode.log" 2>&1 || rc=$?
    python3 scripts/test_cache.py store --root "$root" --cache "$consumer_cache" --name "consumer_$mode" --rc "$rc" ||
      echo "test.sh: consumer ($mode): the cache was not updated (it runs again next time)"
    if [ "$rc" -eq 0 ]; then
      passed=$((passed + 1))
      echo "   $mode: $(grep -E '^consumer' "$logs/consumer-$mode.log" | tail -n 1); kit_test: $(grep -E 'tests passed' "$logs/consumer-$mode.log" | tail -n 1)"
    else
      failed=$((failed + 1)); tail -n 30 "$logs/consumer-$mode.log"
      echo "test.sh: consumer ($mode) FAILED"
    fi
  done
}

# The trees of the wanted stages, the longest cold builds first (asan, release, clang, tsan,
# fuzz). slurm builds in the release tree (its preset only `campaign`); the consumers need the
# release tree configured (built first when it is wanted: the install reads it).
declare -A stage_build=() conf_secs=()
trees=()
want asan && trees+=("asan:asan") && stage_build[asan]=asan
if want release; then trees+=("release:release"); stage_build[release]=release; elif want slurm; then trees+=("slurm:release"); fi
want slurm && stage_build[slurm]=${stage_build[release]:-slurm}
want clang && trees+=("clang:clang") && stage_build[clang]=clang
want tsan && trees+=("tsan:tsan") && stage_build[tsan]=tsan
want fuzz && trees+=("fuzz:fuzz")
stage_tree=([release]=release [slurm]=release [asan]=asan [clang]=clang [tsan]=tsan)
n_trees=${#trees[@]}
build_lanes_used=$(( lanes < n_trees ? lanes : n_trees )); [ "$build_lanes_used" -ge 1 ] || build_lanes_used=1
lane_jobs=$(( jobs / build_lanes_used )); [ "$lane_jobs" -ge 1 ] || lane_jobs=1
build_slots=$(( lane_jobs < jobs ? lane_jobs : jobs ))
if [ "$n_trees" -gt 0 ]; then
  echo "== configure, then one pool of $jobs slots: build ${trees[*]} ($build_lanes_used at a time, -j $lane_jobs each), each stage's tests as soon as its tree is built"
  for spec in "${trees[@]}"; do
    preset=${spec%%:*}; configure=${spec#*:}
    # configured one after the other (seconds when warm), before any build writes .ninja_log
    c0=$(date +%s)
    run_quiet "$logs/$preset-configure.log" cmake --preset "$configure"
    conf_secs[$preset]=$(( $(date +%s) - c0 ))
    mark_ninja "build/$configure"
  done
fi
pool_t0=$(date +%s)
for spec in "${trees[@]}"; do add_task "build:${spec%%:*}" "$build_slots" ""; done
for st in asan tsan release clang; do
  want "$st" || continue
  add_task "shard:$st:1" 1 "planned:$st"; add_task "shard:$st:2" 1 "planned:$st"
done
want fuzz && add_task stage:fuzz 1 built:fuzz # a placeholder: its fuzzers' tasks when built
want consumers && add_task stage:consumers 1 "$(want release && echo built:release)"
want slurm && add_task shard:slurm:1 1 planned:slurm
run_pool
build_wall=0
for spec in "${trees[@]}"; do
  id=build:${spec%%:*}; e=$(( task_t0[$id] + task_secs[$id] ))
  [ "$e" -le "$build_wall" ] || build_wall=$e
done
[ -n "${build_secs[slurm]:-}" ] || build_secs[slurm]=0 # built with release
for st in $all_stages; do
  want "$st" && [ -n "${stage_last[$st]:-}" ] && stage_times+=("$st ${build_secs[$st]:-0} ${stage_first[$st]} ${stage_last[$st]} ${stage_slot_secs[$st]}")
done
if [ "$build_failed" -gt 0 ]; then
  report
  echo "test.sh: $passed passed, $((failed + build_failed)) failed"
  exit 1
fi

command -v ccache >/dev/null 2>&1 && echo "   ccache: $(ccache --print-stats 2>/dev/null | awk -F'\t' '$1=="direct_cache_hit"||$1=="preprocessed_cache_hit"{h+=$2} $1=="cache_miss"{m+=$2} END{if(h+m>0) printf "%d hits, %d misses", h, m; else print "no statistics"}')"
report
echo "== done in $(( $(date +%s) - t0 )) s"
echo "test.sh: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
