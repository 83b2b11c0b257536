#!/usr/bin/env bash
# tests/robustness/test_cache.sh TEST_CACHE_PY WORKDIR — scripts/test_cache.py keys a Catch2 case by
# what it reads, and reuses only what passed with the same inputs. A small project of its own in
# WORKDIR (a git checkout: a header, two test files a.test.cpp and b.test.cpp compiled as one unity
# batch into test_demo, as tests/CMakeLists.txt compiles an area, and catch_discover_tests) is
# built, run through plan / ctest -I / record as scripts/test.sh does, then edited:
#   - nothing changed: every case reused;
#   - a comment line added to a.test.cpp, then an expected value in one of its cases: a's cases
#     run, b's are reused (a key of the whole program would re-run b's);
#   - a helper added at namespace scope of a.test.cpp (b, after it in the batch, sees it): both run;
#   - the header edited: both run (a key of the case's own file only would reuse b's);
#   - a case of b made to fail: it keeps no key and runs again next time, the others are reused;
#   - the build's description: a test preset's option or a comment in a CMakeLists.txt re-runs
#     nothing, a compile definition there re-runs both (their build changed); a data file: both;
# and the steps that are no ctest entry (test.sh's fuzzers and consumer checks): a crashed command
# is never reused, a clean one is until an input or a value changes.
set -u
cache_py=$1 work=$2
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work"
mkdir -p "$work/src/include" "$work/src/tests/demo"
src=$work/src
cd "$src" || fail "no $src"

cat >CMakeLists.txt <<'EOF'
cmake_minimum_required(VERSION 3.25)
project(demo LANGUAGES CXX)
enable_testing()
add_subdirectory(tests)
EOF
cat >CMakePresets.json <<'EOF'
{ "version": 6,
  "configurePresets": [{ "name": "p", "generator": "Ninja", "binaryDir": "${sourceDir}/build/p",
                         "cacheVariables": { "CMAKE_BUILD_TYPE": "" } }],
  "buildPresets": [{ "name": "p", "configurePreset": "p" }],
  "testPresets": [{ "name": "p", "configurePreset": "p" }] }
EOF
cat >tests/CMakeLists.txt <<'EOF'
find_package(Catch2 2 REQUIRED)
include(Catch)
add_library(demo_main STATIC main.cpp)
target_link_libraries(demo_main PUBLIC Catch2::Catch2)
# one unity batch of the area's files, included relative to tests/ (as mms_unity_sources writes it)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/unity/test_demo_0.cpp
  CONTENT "#include \"demo/a.test.cpp\"\n#include \"demo/b.test.cpp\"\n" @ONLY)
add_executable(test_demo ${CMAKE_CURRENT_BINARY_DIR}/unity/test_demo_0.cpp)
target_include_directories(test_demo PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(test_demo PRIVATE demo_main)
catch_discover_tests(test_demo TEST_PREFIX "demo:" EXTRA_ARGS -w NoTests)
EOF
cat >tests/main.cpp <<'EOF'
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
EOF
cat >include/demo.hpp <<'EOF'
#pragma once
inline int twice(int x) { return 2 * x; }
EOF
cat >tests/demo/a.test.cpp <<'EOF'
#include <catch2/catch.hpp>
#include "demo.hpp"
TEST_CASE("a: twice 2", "[a]") { CHECK(twice(2) == 4); }
TEST_CASE("a: twice 3, with a [bracket], a comma", "[a]") { CHECK(twice(3) == 6); }
EOF
cat >tests/demo/b.test.cpp <<'EOF'
#include <catch2/catch.hpp>
#include "demo.hpp"
TEST_CASE("b: twice 5", "[b]") { CHECK(twice(5) == 10); }
TEST_CASE("b: twice 0", "[b]") { CHECK(twice(0) == 0); }
EOF
printf 'build/\n' >.gitignore
git init -q . && git add -A || fail "git init"

build() { cmake --build --preset p >"$work/build.log" 2>&1 || fail "build: $(tail -n 20 "$work/build.log")"; }
# cycle LABEL EXPECTED_RUN: plan, ctest -I the planned numbers, record; the names that ran must be
# EXPECTED_RUN (sorted, '|'-separated; '-' none).
cycle() {
  local label=$1 expected=$2 planned total n numbers ran
  planned=$(python3 "$cache_py" plan --root "$src" --tree build/p --preset p) || fail "$label: plan failed"
  read -r _ total n numbers <<<"$planned"
  [ "$total" = 4 ] || fail "$label: $total tests listed, not 4: $planned"
  rm -f "$work/junit.xml"
  if [ "$n" -gt 0 ]; then
    ctest --preset p -I "0,0,0,$numbers" --output-junit "$work/junit.xml" >"$work/ctest-$label.log" 2>&1
  fi
  python3 "$cache_py" record --root "$src" --tree build/p --preset p --junit "$work/junit.xml" ||
    fail "$label: record failed"
  if [ "$n" -gt 0 ]; then
    ran=$(sed -n 's/.*Test *#[0-9]*: \(demo:.*[^ ]\) \.\.\..*/\1/p' "$work/ctest-$label.log" | sort | paste -sd'|')
  else
    ran=-
  fi
  [ "$ran" = "$expected" ] || fail "$label: ran '$ran', expected '$expected' (plan: $planned)"
  echo "ok: $label: ran ${ran//|/, }"
}
A="demo:a: twice 2|demo:a: twice 3, with a [bracket], a comma"
B="demo:b: twice 0|demo:b: twice 5"

cmake --preset p >"$work/configure.log" 2>&1 || fail "configure: $(tail -n 20 "$work/configure.log")"
build
cycle first "$A|$B"
cycle unchanged -
sed -i '1i // a comment line added at the top' tests/demo/a.test.cpp && build
cycle "a comment in a.test.cpp" "$A"
sed -i 's/twice(2) == 4/twice(2) != 5/' tests/demo/a.test.cpp && build
cycle "a case body of a.test.cpp" "$A"
printf 'static int helper_of_a() { return 1; }\n' >>tests/demo/a.test.cpp && build
cycle "a helper at namespace scope of a.test.cpp" "$A|$B"
printf '// the header edited\n' >>include/demo.hpp && build
cycle "the header" "$A|$B"
sed -i 's/twice(0) == 0/twice(0) == 1/' tests/demo/b.test.cpp && build
cycle "a failing case of b.test.cpp" "demo:b: twice 0|demo:b: twice 5"
grep -q 'demo:b: twice 0 .*Failed' "$work/ctest-a failing case of b.test.cpp.log" ||
  fail "the failing case did not fail: $(cat "$work/ctest-a failing case of b.test.cpp.log")"
cycle "after the failure, nothing changed" "demo:b: twice 0"
sed -i 's/twice(0) == 1/twice(0) == 0/' tests/demo/b.test.cpp && build
cycle "the failure fixed" "demo:b: twice 0|demo:b: twice 5"
cycle "unchanged again" -
# The build's description reaches a Catch2 case only through its build and its ctest entry.
sed -i 's/"configurePreset": "p" }] }/"configurePreset": "p", "output": { "verbosity": "default" } }] }/' CMakePresets.json
grep -q verbosity CMakePresets.json || fail "the test preset was not edited"
cycle "a test preset's output option" -
printf '# a comment in the build description\n' >>tests/CMakeLists.txt && build
cycle "a comment in the tests' CMakeLists.txt" -
printf 'target_compile_definitions(test_demo PRIVATE DEMO_FLAG=1)\n' >>tests/CMakeLists.txt && build
cycle "a compile definition in the tests' CMakeLists.txt" "$A|$B"
printf 'a data file\n' >data.txt
cycle "a data file of the checkout" "$A|$B"

# The steps: a crash (a signal) is never reused; a clean run is, until its input or value changes.
steps=$work/steps.json
mkdir -p "$work/corpus" && echo seed >"$work/corpus/one"
step() { # step EXPECTED VALUE COMMAND...
  local expected=$1 value=$2 got; shift 2
  got=$(python3 "$cache_py" run --root "$src" --cache "$steps" --name fuzz_demo --input "$work/corpus" \
          --value "$value" --log "$work/step.log" -- "$@")
  [ "$got" = "$expected" ] || fail "step '$*' with $value: '$got', expected '$expected'"
}
step "RAN -11" s=1 bash -c 'kill -SEGV $$'
step "RAN -11" s=1 bash -c 'kill -SEGV $$'
echo "ok: a crashed step keeps no key: run again"
step "RAN 0" s=1 true
step REUSED s=1 true
step "RAN 0" s=2 true
echo seed2 >"$work/corpus/two"
step "RAN 0" s=2 true
step REUSED s=2 true
step "RAN 1" s=2 false
step "RAN 0" s=2 true
echo "ok: a clean step is reused until its value or input changes; a failed one loses its key"
python3 "$cache_py" reusable --root "$src" --cache "$steps" --name consumer --input include >/dev/null &&
  fail "a step never run was reusable"
python3 "$cache_py" store --root "$src" --cache "$steps" --name consumer --rc 0 || fail "store"
python3 "$cache_py" reusable --root "$src" --cache "$steps" --name consumer --input include >/dev/null ||
  fail "a stored step was not reusable"
MMS_TEST_CACHE=0 python3 "$cache_py" reusable --root "$src" --cache "$steps" --name consumer --input include \
  >/dev/null && fail "MMS_TEST_CACHE=0 reused a step"
echo "ok: reusable / store as test.sh's consumer checks call them; MMS_TEST_CACHE=0 reuses nothing"
