# One Google Benchmark program per area: bench/bench_<area>.cpp. A program may add link libraries
# in bench/bench_<area>.cmake (it sees MMS_BENCH_TARGET).
find_package(benchmark 1.7 REQUIRED)
file(GLOB _mms_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(_src IN LISTS _mms_benches)
  get_filename_component(_name ${_src} NAME_WE)
  set(MMS_BENCH_TARGET ${_name})
  mms_add_program(${_name} SOURCES ${_src} LIBS benchmark::benchmark_main)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_name}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${_name}.cmake)
  endif()
endforeach()
