# The planning examples as smoke tests: each must plan and exit 0 (only when they are built).
if(custom_vehicle IN_LIST MMS_BUILT_EXAMPLES)
  add_test(NAME "planning: custom_vehicle example plans"
    COMMAND custom_vehicle --out ${CMAKE_CURRENT_BINARY_DIR}/out/custom_vehicle)
endif()
if(valley_way_out IN_LIST MMS_BUILT_EXAMPLES)
  add_test(NAME "planning: valley_way_out example plans (greedy KA*)"
    COMMAND valley_way_out --planner kastar-greedy --out ${CMAKE_CURRENT_BINARY_DIR}/out/valley_way_out)
endif()
