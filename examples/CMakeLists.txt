# One program per example: examples/<name>.cpp. Flags by CLI11, JSON by nlohmann-json (mms::io).
find_package(CLI11 2 REQUIRED)
if(NOT MMS_HAVE_IO)
  message(FATAL_ERROR "the examples need nlohmann-json (Debian nlohmann-json3-dev) for mms::io")
endif()
# With GDAL (mms::gdal) the programs that take --dem also take GeoTIFF and the other GDAL rasters.
set(_mms_dem_libs "")
if(MMS_HAVE_GDAL)
  set(_mms_dem_libs mms::gdal)
endif()
# MMS_EXAMPLES_FOR_TESTS_ONLY (the clang stage, docs/testing.md): the examples no test runs are
# left out of `all` there (the release stage proves they build); a new example is built by default.
option(MMS_EXAMPLES_FOR_TESTS_ONLY "Build only the examples a test runs" OFF)
set(_mms_examples_no_test_runs tracking_task collision_avoidance performance_envelope)
file(GLOB _mms_examples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_src IN LISTS _mms_examples)
  get_filename_component(_name ${_src} NAME_WE)
  mms_add_program(${_name} SOURCES ${_src} LIBS mms::io CLI11::CLI11 ${_mms_dem_libs})
  target_include_directories(${_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(MMS_EXAMPLES_FOR_TESTS_ONLY AND _name IN_LIST _mms_examples_no_test_runs)
    set_target_properties(${_name} PROPERTIES EXCLUDE_FROM_ALL ON)
  endif()
endforeach()
