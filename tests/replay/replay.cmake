# tests/replay: scripts/replay.py checked by Python scripts, not a Catch2 executable:
# "bad input" (malformed CSVs: exit 2, one line, no page) and "headless browser" (the page in
# Debian's chromium over the DevTools protocol; skips, exit 77, where chromium or libjs-three is
# absent, fails under CI=true). Screenshots go to <build>/tests/replay-shots.
# Not registered in sanitizer builds: nothing of it is C++, the release and clang runs cover it.
if(CMAKE_CXX_FLAGS MATCHES "sanitize")
  return()
endif()
# Debian's python3 first, as scripts/deps.sh does (a python3 earlier on PATH may be a venv).
find_program(MMS_REPLAY_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(MMS_REPLAY_PYTHON NAMES python3)
if(NOT MMS_REPLAY_PYTHON)
  message(STATUS "mms: no python3, the replay tests are not registered")
  return()
endif()
set(_replay_test ${CMAKE_CURRENT_LIST_DIR}/replay_test.py)
add_test(NAME "replay: bad input" COMMAND ${MMS_REPLAY_PYTHON} ${_replay_test} bad-input)
# These read scripts/replay.py and the fixtures fixture.py writes, none of the C++
# (scripts/test_cache.py: not re-run after a C++ edit); the mission program's replay is keyed by it.
set_tests_properties("replay: bad input" PROPERTIES TIMEOUT 120 LABELS mms-cache:reads-no-sources)
foreach(_case full lean)
  add_test(NAME "replay: headless browser, ${_case} fixture"
    COMMAND ${MMS_REPLAY_PYTHON} ${_replay_test} browser --fixture ${_case} --shots ${CMAKE_CURRENT_BINARY_DIR}/replay-shots)
  set_tests_properties("replay: headless browser, ${_case} fixture" PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS mms-cache:reads-no-sources)
endforeach()
# The real mission program's output, when the examples are built.
if(mission IN_LIST MMS_BUILT_EXAMPLES)
  add_test(NAME "replay: headless browser, mission program output"
    COMMAND ${MMS_REPLAY_PYTHON} ${_replay_test} browser --mission $<TARGET_FILE:mission>
      --shots ${CMAKE_CURRENT_BINARY_DIR}/replay-shots)
  set_tests_properties("replay: headless browser, mission program output"
    PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
