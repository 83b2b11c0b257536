# test_robustness: the bad-input matrix needs mms::io (the config reader).
if(MMS_HAVE_IO)
  target_link_libraries(${MMS_TEST_TARGET} PRIVATE mms::io)
else()
  set_target_properties(${MMS_TEST_TARGET} PROPERTIES EXCLUDE_FROM_ALL ON)
endif()

# Determinism: the mission program replayed with the same seed on 1 and 2 threads writes the same
# trajectory (a 4 s flight on the embedded valley; solve_ms, a wall-clock timing, excluded).
if(MMS_BUILD_EXAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/examples/mission.cpp)
  add_test(NAME "robustness: mission same seed on 1 and 2 threads gives a byte-identical trajectory"
    COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/same_seed_replay.sh $<TARGET_FILE:mission>
      ${CMAKE_CURRENT_BINARY_DIR}/out/same_seed_replay --duration-s 4)
endif()

# The mission program in the bad-input matrix: the classes tests/io's cases do not cover (NaN/inf,
# wrong entry sizes, out of range, huge). Each: exit 2, one stderr line naming the problem, no output.
if(MMS_BUILD_EXAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/examples/mission.cpp)
  set(_mms_cli_cases
    "wind-nan|wind-mps must be finite|--wind-mps|nan"
    "wind-inf|wind-mps must be finite|--wind-mps|inf"
    "wind-from-nan|wind-from-deg must be finite|--wind-from-deg|nan"
    "duration-minus-inf|duration-s must be finite and >= 0|--duration-s|-inf"
    "duration-huge|duration_s above 1e6 s|--duration-s|1e300"
    "threads-huge|threads must be at most 1024|--threads|5000"
    "goal-two-numbers|--goal needs 3 comma-separated numbers|--goal|1,2"
    "start-overflow|'1e999' is not a number|--start|1e999,0,900"
    "obstacle-nan-radius|'nan' is not a finite number|--obstacle|1,2,3,nan"
    "intruder-six-numbers|--intruder needs 7 comma-separated numbers|--intruder|1000,1000,900,30,1,2")
  foreach(_cell IN LISTS _mms_cli_cases)
    string(REPLACE "|" ";" _cell "${_cell}")
    list(POP_FRONT _cell _case _needle)
    add_test(NAME "robustness: mission bad input ${_case}: exit 2, one stderr line naming it, no output"
      COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/cli_bad_input.sh $<TARGET_FILE:mission>
        ${CMAKE_CURRENT_BINARY_DIR}/out/cli_bad_input ${_case} ${_needle} ${_cell})
  endforeach()
endif()
