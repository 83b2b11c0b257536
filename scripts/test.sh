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
#   4. libFuzzer targets, MMS_FUZZ_SECONDS each (30), MMS_JOBS of them at once
#   5. consumer checks: find_package(mms) against an installed prefix, and add_subdirectory(mms)
# The trees are configured and built first, two side by side (MMS_BUILD_LANES, default 2, each
# at -j MMS_JOBS/lanes: a warm run's single recompiles of the trees then use both cores; 1 builds
# them one after the other at -j MMS_JOBS), then each stage runs its tests.
# A ctest entry that passed before is not run again while nothing it depends on changed
# (scripts/test_cache.py: a Catch2 case its own file, the other test files' namespace-scope
# surface, the other C++ files and its program's build; any other entry its programs' and
# scripts' content; the checkout's other files, the shared data, the environment); each stage
# says how many it ran and reused. The fuzzers and the consumer checks are reused alike while
# their programs, corpora, installed files and sources are unchanged. `--all` (or
# MMS_TEST_CACHE=0) runs every test. A fresh build tree (CI's clean clone) runs everything.
# Then a table of each stage's build and test wall times and the ten slowest compiles of this run
# (from each build folder's .ninja_log). `--stage NAME` (repeatable, or a comma list) runs only
# those stages: release, slurm, asan, clang, tsan, fuzz, consumers.
# Ends with one line "test.sh: N passed, M failed". Exit 0 only if everything passed.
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
stage_times=()  # "name build-seconds test-seconds"
declare -A build_secs=() # preset -> wall seconds of its tree's configure + build
ninja_marks=()  # "build-dir lines": .ninja_log length before this run's build there

# stage_begin NAME / stage_end NAME: the stage's wall time after its build (the build phase
# timed each tree's build) for the closing table.
stage_begin() { stage_t0=$(date +%s); }
stage_end() { stage_times+=("$1 ${build_secs[$1]:-0} $(( $(date +%s) - stage_t0 ))"); }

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
    echo "== stage wall times (build: configure + build of the stage's tree, ${build_lanes_used:-1} tree(s) at a time, ${build_wall:-0} s of wall for all; test: the stage after it)"
    printf '   %-10s %7s %7s\n' stage build test
    local name b t
    for e in "${stage_times[@]}"; do
      read -r name b t <<<"$e"
      printf '   %-10s %5d s %5d s\n' "$name" "$b" "$t"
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

# build_trees PRESET:CONFIGURE...: configures and builds the trees, `lanes` at a time, each at
# -j jobs/lanes (at least 1), so the cores stay busy when each tree recompiles one object (a warm
# run after an edit). Each tree's logs are its own ($logs/PRESET-configure.log, -build.log); its
# wall time goes to the stage table. A failed build shows its log's tail and stops the run.
build_trees() {
  local n=$# lane_jobs spec preset configure
  build_lanes_used=$(( lanes < n ? lanes : n )); [ "$build_lanes_used" -ge 1 ] || build_lanes_used=1
  lane_jobs=$(( jobs / build_lanes_used )); [ "$lane_jobs" -ge 1 ] || lane_jobs=1
  echo "== configure + build: $*, $build_lanes_used at a time, -j $lane_jobs each"
  local b0; b0=$(date +%s)
  local -A conf_secs=()
  for spec in "$@"; do
    preset=${spec%%:*}; configure=${spec#*:}
    # configured one after the other (seconds when warm), before any build writes .ninja_log
    local c0; c0=$(date +%s)
    run_quiet "$logs/$preset-configure.log" cmake --preset "$configure"
    conf_secs[$preset]=$(( $(date +%s) - c0 ))
    mark_ninja "build/$configure"
  done
  for spec in "$@"; do
    preset=${spec%%:*}
    while [ "$(jobs -rp | wc -l)" -ge "$build_lanes_used" ]; do wait -n || true; done
    ( s=$(date +%s); rc=0
      cmake --build --preset "$preset" -j "$lane_jobs" >"$logs/$preset-build.log" 2>&1 || rc=$?
      echo "$rc $(( $(date +%s) - s ))" >"$logs/$preset-build.rc" ) &
  done
  wait
  build_wall=$(( $(date +%s) - b0 ))
  local rc secs bad=0
  for spec in "$@"; do
    preset=${spec%%:*}
    read -r rc secs <"$logs/$preset-build.rc" || { rc=1; secs=0; }
    rm -f "$logs/$preset-build.rc"
    build_secs[$preset]=$(( conf_secs[$preset] + secs ))
    if [ "$rc" -ne 0 ]; then
      tail -n 60 "$logs/$preset-build.log"
      echo "test.sh: FAILED: cmake --build --preset $preset (log: $logs/$preset-build.log)"
      bad=$((bad + 1))
    else
      echo "   $preset: configured in ${conf_secs[$preset]} s, built in $secs s"
    fi
  done
  if [ "$bad" -gt 0 ]; then
    report
    echo "test.sh: $passed passed, $((failed + bad)) failed"
    exit 1
  fi
}

# ctest_stage PRESET [CONFIGURE_PRESET]: the test preset PRESET in the tree of the configure
# preset of that name (or CONFIGURE_PRESET: the slurm stage tests in the release tree), built by
# build_trees. Only the tests whose key changed since they last passed run (scripts/test_cache.py).
ctest_stage() {
  local preset=$1 configure=${2:-$1}
  local tree="build/$configure" log="$logs/$preset-ctest.log" junit="$root/$logs/$preset-ctest.xml" rc=0
  local planned total_sel to_run numbers reused
  planned=$(python3 scripts/test_cache.py plan --root "$root" --tree "$tree" --preset "$preset") || {
    echo "test.sh: FAILED: scripts/test_cache.py plan for $preset"; failed=$((failed + 1)); return 0; }
  read -r _ total_sel to_run numbers <<<"$planned"
  reused=$((total_sel - to_run))
  echo "== $preset: ctest: $to_run to run, $reused reused from their passing run with the same inputs"
  rm -f "$junit"
  if [ "$to_run" -eq 0 ]; then
    echo "no test to run: all $total_sel reused" >"$log"
    if [ "$total_sel" -eq 0 ]; then
      failed=$((failed + 1)); echo "test.sh: $preset has no tests"
    else
      passed=$((passed + reused))
    fi
    return 0
  fi
  # -I 0,0,0,N...: exactly those test numbers (the preset's filters still apply)
  ctest --preset "$preset" -j "$jobs" -I "0,0,0,$numbers" --output-junit "$junit" >"$log" 2>&1 || rc=$?
  python3 scripts/test_cache.py record --root "$root" --tree "$tree" --preset "$preset" --junit "$junit" ||
    echo "test.sh: $preset: the test cache was not updated (the next run runs these tests again)"
  local total fails
  total=$(sed -n 's/.*tests failed out of \([0-9]*\).*/\1/p' "$log" | tail -n 1)
  fails=$(sed -n 's/.* \([0-9]*\) tests failed out of.*/\1/p' "$log" | tail -n 1)
  total=${total:-0}; fails=${fails:-0}
  if [ "$rc" -ne 0 ] || [ "$total" -eq 0 ]; then
    grep -E 'Failed|\*\*\*|Not Run|No tests' "$log" | head -n 40 || true
    tail -n 5 "$log"
    failed=$((failed + (fails > 0 ? fails : 1)))
    passed=$((passed + total - fails + reused))
    echo "test.sh: $preset tests FAILED (log: $log)"
  else
    passed=$((passed + total + reused))
    echo "   $preset: $total run, $reused reused from the passing run of the same inputs; $(grep -E 'tests passed' "$log" | tail -n 1)"
    # A skipped test says so on one line (ctest does not show why: ctest -V -R NAME does).
    sed -n 's/^[[:space:]]*[0-9]* - \(.*\) (Skipped)$/   skipped: \1/p' "$log"
  fi
}

# The trees of the wanted stages, the longest builds first (a cold run's: asan, release, clang,
# tsan, fuzz), so the two lanes end close together. slurm builds in the release tree (its preset
# only `campaign`); consumers only need the release tree configured (below).
trees=()
want asan && trees+=("asan:asan")
if want release; then trees+=("release:release"); elif want slurm; then trees+=("slurm:release"); fi
want clang && trees+=("clang:clang")
want tsan && trees+=("tsan:tsan")
want fuzz && trees+=("fuzz:fuzz")
[ ${#trees[@]} -gt 0 ] && build_trees "${trees[@]}"
[ -n "${build_secs[slurm]:-}" ] || build_secs[slurm]=0 # built with release

# (slurm: the campaign's Slurm recipe, on the release tree's campaign program)
for stage in release slurm asan clang; do
  want "$stage" || continue
  stage_begin
  if [ "$stage" = slurm ]; then ctest_stage slurm release; else ctest_stage "$stage"; fi
  stage_end "$stage"
done

# ThreadSanitizer: only the tests whose code runs on a ThreadPool (optimizers, NMPC, closed loop,
# the campaign's missions in parallel), built alone (the tsan build preset lists those targets)
# and filtered by the tsan test preset.
if want tsan; then
  stage_begin
  TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" ctest_stage tsan
  stage_end tsan
fi

# Fuzzers: each runs on a scratch copy of its seed corpus for a bounded time, MMS_JOBS of them at
# once (each is single-threaded: run one after the other, they left a core idle for the stage).
# A target whose program (with its libraries), seed corpus, MMS_FUZZ_SECONDS, this script and the
# environment are those of its last clean run is reused (scripts/test_cache.py run); a crash or a
# failure keeps no key and runs next time. `--all` / MMS_TEST_CACHE=0 runs them all.
if want fuzz; then
  stage_begin
  echo "== fuzz: ${fuzz_seconds}s per target, $jobs at a time"
  fuzz_names=()
  mkdir -p build/fuzz/corpus-work
  for fz in build/fuzz/tests/fuzz/fuzz_*; do
    [ -x "$fz" ] || continue
    name=$(basename "$fz"); name=${name#fuzz_}
    work=build/fuzz/corpus-work/$name
    rm -f "$work.rc"
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
    # the scratch copy made only when the target runs; the outcome ("REUSED" or "RAN <rc>") to $work.rc
    ( python3 scripts/test_cache.py run --root "$root" --cache build/fuzz/mms-test-cache-fuzz.json \
        --name "fuzz_$name" --input "$fz" --input "tests/fuzz/corpus/$name" --input scripts/test.sh \
        --value "MMS_FUZZ_SECONDS=$fuzz_seconds" --log "$logs/fuzz-$name.log" -- \
        bash -c 'rm -rf "$1" && mkdir -p "$1" && { [ ! -d "$2" ] || cp -r "$2/." "$1/"; } &&
                 exec "$3" -max_total_time="$4" -print_final_stats=1 "$1"' _ \
          "$work" "tests/fuzz/corpus/$name" "$fz" "$fuzz_seconds" >"$work.rc" 2>&1 || true ) &
    fuzz_names+=("$name")
  done
  wait
  fuzz_reused=0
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
  stage_end fuzz
fi

# Consumers: an installed mms found with find_package, and mms pulled in with add_subdirectory.
if want consumers; then
  stage_begin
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
  consumer_cache=build/release/mms-test-cache-consumers.json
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
  stage_end consumers
fi

command -v ccache >/dev/null 2>&1 && echo "   ccache: $(ccache --print-stats 2>/dev/null | awk -F'\t' '$1=="direct_cache_hit"||$1=="preprocessed_cache_hit"{h+=$2} $1=="cache_miss"{m+=$2} END{if(h+m>0) printf "%d hits, %d misses", h, m; else print "no statistics"}')"
report
echo "== done in $(( $(date +%s) - t0 )) s"
echo "test.sh: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
