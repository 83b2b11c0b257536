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
# The examples of MMS_BUILT_EXAMPLES (cmake/mms_helpers.cmake: every one, or MMS_EXAMPLES_ONLY's).
foreach(_name IN LISTS MMS_BUILT_EXAMPLES)
  mms_add_program(${_name} SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${_name}.cpp LIBS mms::io CLI11::CLI11 ${_mms_dem_libs})
  target_include_directories(${_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
