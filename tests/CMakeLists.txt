# One Catch2 executable per unit area: tests/<area>/*.test.cpp -> test_<area>.
# An area may add link libraries or extra targets in tests/<area>/area.cmake (it sees
# MMS_TEST_TARGET), so adding a test file or an area never touches this file.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(mms_catch_main STATIC main.cpp)
target_link_libraries(mms_catch_main PUBLIC Catch2::Catch2)
target_compile_features(mms_catch_main PUBLIC cxx_std_20)

file(GLOB _mms_areas LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir IN LISTS _mms_areas)
  if(NOT IS_DIRECTORY ${_dir})
    continue()
  endif()
  get_filename_component(_area ${_dir} NAME)
  file(GLOB_RECURSE _srcs CONFIGURE_DEPENDS ${_dir}/*.test.cpp)
  if(NOT _srcs)
    continue()
  endif()
  set(MMS_TEST_TARGET test_${_area})
  mms_add_program(${MMS_TEST_TARGET} SOURCES ${_srcs} LIBS mms_catch_main)
  target_include_directories(${MMS_TEST_TARGET} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(EXISTS ${_dir}/area.cmake)
    include(${_dir}/area.cmake)
  endif()
  catch_discover_tests(${MMS_TEST_TARGET} TEST_PREFIX "${_area}: "
    PROPERTIES ENVIRONMENT "MMS_SHARED_DATA_DIR=${MMS_SHARED_DATA_DIR}")
endforeach()

# Script tests that are not Catch2 executables (scripts/replay.py in headless Chromium).
include(${CMAKE_CURRENT_SOURCE_DIR}/replay/replay.cmake)

# The fuzz targets' seed corpora, replayed without libFuzzer (tests/fuzz/replay.cmake).
if(NOT MMS_BUILD_FUZZERS)
  include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay.cmake)
endif()
