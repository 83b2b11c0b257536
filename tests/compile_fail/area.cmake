# The compile-fail suite: one ctest case compile_fail.<point>.<mistake> per wrong program
# tests/compile_fail/<point>.<mistake>.cpp (its "// expect-concept: Name" line says which
# concept the diagnostic must name). Each case is one -fsyntax-only compile with the compiler of
# this configuration (g++ or clang++). The fixed variants (-DMMS_CF_FIXED) compile into
# test_compile_fail (fixed_variants.test.cpp), proving each case fails for its mistake only.
get_target_property(_mms_cf_eigen Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(_mms_cf_includes "${PROJECT_SOURCE_DIR}/include")
foreach(_inc IN LISTS _mms_cf_eigen)
  string(APPEND _mms_cf_includes "|${_inc}")
endforeach()
file(GLOB _mms_cf_cases CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.cpp)
foreach(_case IN LISTS _mms_cf_cases)
  if(_case MATCHES "\\.test\\.cpp$")
    continue()
  endif()
  get_filename_component(_name ${_case} NAME_WLE)
  file(STRINGS ${_case} _expect REGEX "^// expect-concept: ")
  string(REGEX REPLACE "^// expect-concept: *([A-Za-z_]+).*" "\\1" _concept "${_expect}")
  if(NOT _concept)
    message(FATAL_ERROR "${_case}: no '// expect-concept: Name' line")
  endif()
  add_test(NAME compile_fail.${_name}
    COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DCXX_ID=${CMAKE_CXX_COMPILER_ID}
            -DSOURCE=${_case} "-DINCLUDES=${_mms_cf_includes}" -DCONCEPT=${_concept}
            -P ${CMAKE_CURRENT_LIST_DIR}/check_compile_fail.cmake)
  # The compile reads its case and the headers under include/ (-I), nothing else of the checkout:
  # scripts/test_cache.py re-runs it after an edit there, not after any C++ edit.
  set_tests_properties(compile_fail.${_name} PROPERTIES
    LABELS "mms-cache:reads-sources-under=include;mms-cache:reads-sources-under=tests/compile_fail")
endforeach()
