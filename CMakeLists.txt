cmake_minimum_required(VERSION 3.25)
project(mms VERSION 0.1.0 DESCRIPTION "Mission management for fixed-wing UAVs (header-only)"
        LANGUAGES CXX)

# Options default to ON only when mms is the top-level project, so add_subdirectory(mms) in a
# parent project builds nothing extra.
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(MMS_MAIN_PROJECT ON)
else()
  set(MMS_MAIN_PROJECT OFF)
endif()
option(MMS_BUILD_TESTS "Build the Catch2 test suite" ${MMS_MAIN_PROJECT})
option(MMS_BUILD_EXAMPLES "Build the examples (need CLI11 and nlohmann-json)" ${MMS_MAIN_PROJECT})
option(MMS_BUILD_BENCH "Build the Google Benchmark programs" ${MMS_MAIN_PROJECT})
option(MMS_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)
option(MMS_UNITY_TESTS "Compile each test area as MMS_UNITY_BATCHES unity translation units (tests/CMakeLists.txt)" ON)
set(MMS_UNITY_BATCHES 1 CACHE STRING "Unity translation units per test area (1: the shared templates compiled once)")
option(MMS_INSTALL "Generate the install target" ${MMS_MAIN_PROJECT})
option(MMS_WERROR "Treat warnings as errors in mms's own targets" OFF)
option(MMS_WITH_PAGMO "Build the pagmo2 optimizer adapter tests/benchmarks when pagmo is found" ON)
option(MMS_WITH_NLOPT "Build the NLopt optimizer adapter tests/benchmarks when NLopt is found" ON)
option(MMS_WITH_GDAL "The GeoTIFF / GDAL raster DEM reader (mms::gdal) when GDAL is found" ON)

include(GNUInstallDirs)

if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
endif()
find_package(Threads REQUIRED) # the optimizers' thread pool (std::thread)

# The core: Eigen and the standard library, nothing else.
add_library(mms INTERFACE)
add_library(mms::mms ALIAS mms)
target_compile_features(mms INTERFACE cxx_std_20)
target_include_directories(mms INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mms INTERFACE Eigen3::Eigen Threads::Threads)

# Optional mms::io: the JSON writers (summary, QGC plan, GeoJSON) in include/mms/io/.
if(NOT TARGET nlohmann_json::nlohmann_json)
  find_package(nlohmann_json 3 QUIET)
endif()
if(TARGET nlohmann_json::nlohmann_json)
  add_library(mms_io INTERFACE)
  add_library(mms::io ALIAS mms_io)
  set_target_properties(mms_io PROPERTIES EXPORT_NAME io)
  target_link_libraries(mms_io INTERFACE mms nlohmann_json::nlohmann_json)
  set(MMS_HAVE_IO ON)
else()
  set(MMS_HAVE_IO OFF)
endif()

# Optional mms::gdal: GeoTIFF and every raster GDAL reads as a DEM (include/mms/terrain/
# gdal_raster.hpp). Linking it defines MMS_HAVE_GDAL, with which dem_file.hpp hands it every DEM
# that is neither .hgt nor .asc; the core (mms::mms) never sees GDAL. Debian's GDALConfig.cmake
# needs nothing beyond libgdal-dev.
set(MMS_HAVE_GDAL OFF)
if(MMS_WITH_GDAL)
  find_package(GDAL CONFIG QUIET)
  if(TARGET GDAL::GDAL)
    add_library(mms_gdal INTERFACE)
    add_library(mms::gdal ALIAS mms_gdal)
    set_target_properties(mms_gdal PROPERTIES EXPORT_NAME gdal)
    target_link_libraries(mms_gdal INTERFACE mms GDAL::GDAL)
    target_compile_definitions(mms_gdal INTERFACE MMS_HAVE_GDAL=1)
    set(MMS_HAVE_GDAL ON)
  else()
    message(STATUS "mms: GDAL not found (Debian libgdal-dev): no GeoTIFF reader (mms::gdal), DEMs are .hgt and .asc only")
  endif()
endif()

# ccache for our own builds when it is installed (scripts/test.sh compiles three configurations;
# a warm cache turns a rebuild of unchanged files into a lookup). A launcher set by the user wins.
option(MMS_USE_CCACHE "Compile mms's own targets through ccache when it is found" ${MMS_MAIN_PROJECT})
if(MMS_USE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(MMS_CCACHE_PROGRAM ccache)
  if(MMS_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${MMS_CCACHE_PROGRAM})
  endif()
endif()

include(cmake/mms_helpers.cmake)

# The examples before the tests: ninja 1.11 starts the ready objects in the order the targets are
# defined, and an example program is among a tree's longest compiles (the campaign in tsan's, the
# mission program in clang's: defined last, each compiled alone on one core at the end of the
# build while the other idled). Their tests are registered in tests/, which needs no example defined.
if(MMS_BUILD_TESTS)
  enable_testing()
endif()
if(MMS_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(MMS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(MMS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(MMS_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
# The shared specializations (docs/testing.md) reach the programs: the mission program's object
# holds no copy of them, mms_instances one of each. Not where the programs instantiate their own.
if(MMS_BUILD_TESTS AND MMS_BUILD_EXAMPLES AND MMS_EXTERN_TEMPLATES AND TARGET mission)
  add_test(NAME "build: the programs call the heavy specializations compiled once in mms_instances"
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<TARGET_OBJECTS:mission>"
      -DLIBRARY=$<TARGET_FILE:mms_instances> -DPROCESSOR=${CMAKE_SYSTEM_PROCESSOR}
      -P ${PROJECT_SOURCE_DIR}/src/instances/check_extern.cmake)
endif()

if(MMS_INSTALL)
  include(CMakePackageConfigHelpers)
  set(MMS_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/mms)
  install(DIRECTORY include/mms DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  set(_mms_targets mms)
  if(MMS_HAVE_IO)
    list(APPEND _mms_targets mms_io)
  endif()
  if(MMS_HAVE_GDAL)
    list(APPEND _mms_targets mms_gdal)
  endif()
  install(TARGETS ${_mms_targets} EXPORT mmsTargets)
  install(EXPORT mmsTargets NAMESPACE mms:: DESTINATION ${MMS_CMAKE_DIR})
  configure_package_config_file(cmake/mmsConfig.cmake.in
    ${PROJECT_BINARY_DIR}/mmsConfig.cmake INSTALL_DESTINATION ${MMS_CMAKE_DIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/mmsConfigVersion.cmake
    COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
  install(FILES ${PROJECT_BINARY_DIR}/mmsConfig.cmake ${PROJECT_BINARY_DIR}/mmsConfigVersion.cmake
    DESTINATION ${MMS_CMAKE_DIR})
endif()
