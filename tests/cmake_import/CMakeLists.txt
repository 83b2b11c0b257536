# A tiny out-of-tree consumer of mms, built by scripts/test.sh in two ways:
#   -DMMS_CONSUMER_MODE=find_package     against an installed prefix (CMAKE_PREFIX_PATH)
#   -DMMS_CONSUMER_MODE=add_subdirectory with the source tree at MMS_SOURCE_DIR
cmake_minimum_required(VERSION 3.25)
project(mms_consumer LANGUAGES CXX)
set(MMS_CONSUMER_MODE find_package CACHE STRING "find_package or add_subdirectory")
if(MMS_CONSUMER_MODE STREQUAL "find_package")
  find_package(mms 0.1 CONFIG REQUIRED)
else()
  add_subdirectory(${MMS_SOURCE_DIR} mms)
  if(TARGET test_core OR TARGET bench_terrain)
    message(FATAL_ERROR "add_subdirectory(mms) must not build mms's tests or benchmarks")
  endif()
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mms::mms)
if(MMS_CONSUMER_MODE STREQUAL "find_package")
  target_compile_definitions(consumer PRIVATE MMS_CONSUMER_VERSION="${mms_VERSION}")
else()
  target_compile_definitions(consumer PRIVATE MMS_CONSUMER_VERSION="subdir")
endif()

# A user's own contract test: mms::testing's kits run on the user's plug-ins, as a ctest case
# (`ctest --test-dir <build>` runs it; it exits 1 naming every broken rule).
enable_testing()
add_executable(kit_test kit_test.cpp)
target_link_libraries(kit_test PRIVATE mms::mms)
add_test(NAME kit_test COMMAND kit_test)
