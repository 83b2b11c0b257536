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
