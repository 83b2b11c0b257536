# The io unit's tests need nlohmann-json (mms::io): without it the area is not built.
if(MMS_HAVE_IO)
  target_link_libraries(${MMS_TEST_TARGET} PRIVATE mms::io)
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
endif()
