# The io unit's tests need nlohmann-json (mms::io): without it the area is not built.
if(MMS_HAVE_IO)
  target_link_libraries(${MMS_TEST_TARGET} PRIVATE mms::io)
  # the mission program's config reader (examples/common/mission_config.hpp)
  target_include_directories(${MMS_TEST_TARGET} PRIVATE ${PROJECT_SOURCE_DIR}/examples)
else()
  set_target_properties(${MMS_TEST_TARGET} PROPERTIES EXCLUDE_FROM_ALL ON)
endif()

# scripts/plot.py on synthetic runs (all columns, no sense & avoid, planning only, one row, empty):
# only where Debian's python3 has matplotlib.
execute_process(COMMAND /usr/bin/python3 -c "import matplotlib" RESULT_VARIABLE _mms_no_mpl
  OUTPUT_QUIET ERROR_QUIET)
if(_mms_no_mpl EQUAL 0)
  add_test(NAME "io: plot.py draws each figure whose columns exist, and only those"
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_LIST_DIR}/plot_synthetic.py
      ${PROJECT_SOURCE_DIR}/scripts/plot.py ${CMAKE_CURRENT_BINARY_DIR}/out/plot_synthetic)
  # synthetic CSVs through scripts/plot.py, none of the C++ (scripts/test_cache.py: not re-run after a C++ edit)
  set_tests_properties("io: plot.py draws each figure whose columns exist, and only those"
    PROPERTIES LABELS mms-cache:reads-no-sources)
endif()

# The mission program (examples/mission.cpp): every bad input exits 2 with one stderr line and no
# output left behind; the default run plans and exports.
if(mission IN_LIST MMS_BUILT_EXAMPLES)
  foreach(_case dem-missing dem-truncated dem-unparsable dem-extension start-outside goal-outside
                start-under goal-under start-outside-valley start-not-numbers obstacle-negative
                obstacle-short unknown-flag bad-optimizer config-not-json config-unknown-key
                config-wrong-type config-bad-value config-missing)
    add_test(NAME "io: mission bad input ${_case}: exit 2, one stderr line, no output"
      COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/mission_bad_input.sh $<TARGET_FILE:mission>
        ${CMAKE_CURRENT_BINARY_DIR}/out/mission_bad_input ${_case})
    set_tests_properties("io: mission bad input ${_case}: exit 2, one stderr line, no output"
      PROPERTIES ENVIRONMENT "MMS_SHARED_DATA_DIR=${MMS_SHARED_DATA_DIR}" SKIP_REGULAR_EXPRESSION "^skipped:")
  endforeach()
endif()

# The mission program's own runs, each a short leg (a few seconds in release; the demo flies the
# long one): the embedded valley; a time-limit stop (exit 1, outputs still complete); the real
# Aosta tile (skipped with a message without ../shared, failed under CI=true). Each output is
# checked file by file (tests/io/check_mission_output.py).
if(mission IN_LIST MMS_BUILT_EXAMPLES)
  # The obstacle is beside the 48 s leg, detected at the start but off any collision course: on
  # so short a leg an avoidance leaves no time to rejoin before the path ends (goal not reached),
  # which the demo's long leg and the sense & avoid tests cover instead.
  set(_mms_short_valley --goal 18887,7126,882 --obstacle 19200,6300,882,30)
  # At the paper's 1 Hz (the default rate is 2 Hz, mission/solve_rate.hpp): these check the
  # outputs, not the rate, and keep their cost.
  set(_mms_run_valley 0 ok ${_mms_short_valley} --solve-hz 1)
  set(_mms_run_valley-stop 1 "stopped: time_limit" ${_mms_short_valley} --duration-s 10 --solve-hz 10)
  set(_mms_run_aosta 0 ok --start 45.7370,7.3200,950 --goal 45.7370,7.3330,950 --obstacle 45.7415,7.3265,950,30 --solve-hz 1)
  # The same short leg with the L1/TECS autopilot (no sense & avoid: no obstacle).
  set(_mms_run_valley-l1tecs 0 ok --goal 18887,7126,882 --controller l1tecs --no-obstacle)
  # The whole default mission with the camera's bearings-only tracker (the static obstacle's noisy
  # track shows a few m/s: a rule for moving obstacles applied to it turned the avoidance too
  # shallow, 112 m from its surface, a separation_violation): ok, its promise kept.
  set(_mms_run_valley-tracked 0 ok --range-source tracked --threads 1)
  set(_mms_what_valley "a short leg of the embedded valley completes, every output present and parsing back")
  set(_mms_what_valley-stop "a time-limit stop at 10 Hz solves exits 1 with the outputs complete and the stop logged")
  set(_mms_what_aosta "a short leg on the real Aosta tile completes, exports in WGS84")
  set(_mms_what_valley-tracked "the default mission with the camera's tracker keeps its safety radius")
  set(_mms_what_valley-l1tecs "a short leg flown by --controller l1tecs completes at 40 Hz, recorded as l1tecs")
  foreach(_case valley valley-stop aosta valley-l1tecs valley-tracked)
    set(_name "io: mission ${_case}: ${_mms_what_${_case}}")
    add_test(NAME "${_name}"
      COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/mission_run.sh $<TARGET_FILE:mission>
        ${CMAKE_CURRENT_BINARY_DIR}/out/mission_run ${_case} ${_mms_run_${_case}})
    set_tests_properties("${_name}" PROPERTIES
      ENVIRONMENT "MMS_SHARED_DATA_DIR=${MMS_SHARED_DATA_DIR}" SKIP_REGULAR_EXPRESSION "^skipped:")
  endforeach()
endif()
