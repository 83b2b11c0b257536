# src/instances/check_extern.cmake — run by the ctest "build: ..." (CMakeLists.txt): the program's
# objects (OBJECTS, ;-list) must not contain a copy of the shared specializations, and the
# library mms_instances (LIBRARY) must define each. Catches a force-include that no longer
# reaches the programs, a list entry that is not a declaration there, or an entry that no longer
# matches what the programs call (they would compile their own copy again).
# -DNM=... -DOBJECTS=... -DLIBRARY=... -DPROCESSOR=...
set(_symbols
  "mms::dynamics::lanes::sse2::Kernels<mms::dynamics::FixedWing<mms::dynamics::PistonPropeller> >::derive_lanes<false, false>"
  "mms::dynamics::TrimResult<mms::dynamics::FixedWing<mms::dynamics::PistonPropeller> > mms::dynamics::trim<"
  "::score_as<false>("
  "mms::optim::GeneticAlgorithm<mms::optim::SbxPolynomial>::minimize<mms::optim::BatchObjectiveRef&>")
# The AVX2 and AVX-512 lane passes exist on x86 only (MMS_LANES_DISPATCH, dynamics/batch_math.hpp).
if(PROCESSOR MATCHES "^(x86_64|AMD64|amd64|i[3-6]86)$")
  list(APPEND _symbols
    "mms::dynamics::lanes::avx2::Kernels<mms::dynamics::FixedWing<mms::dynamics::PistonPropeller> >::rk4_lanes<false, false>"
    "mms::dynamics::lanes::avx512::Kernels<mms::dynamics::FixedWing<mms::dynamics::PistonPropeller> >::rk4_lanes<false, false>")
endif()
function(defined_symbols out)
  execute_process(COMMAND ${NM} -C --defined-only ${ARGN} OUTPUT_VARIABLE _text RESULT_VARIABLE _rc
    ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "FAIL: ${NM} ${ARGN}: ${_err}")
  endif()
  set(${out} "${_text}" PARENT_SCOPE)
endfunction()
defined_symbols(_program ${OBJECTS})
defined_symbols(_library ${LIBRARY})
foreach(_s IN LISTS _symbols)
  string(FIND "${_library}" "${_s}" _in_library)
  if(_in_library EQUAL -1)
    message(FATAL_ERROR "FAIL: mms_instances does not define ${_s}")
  endif()
  string(FIND "${_program}" "${_s}" _in_program)
  if(NOT _in_program EQUAL -1)
    message(FATAL_ERROR "FAIL: the program compiled its own copy of ${_s} (objects: ${OBJECTS})")
  endif()
endforeach()
list(LENGTH _symbols _n)
message(STATUS "ok: ${_n} shared specializations defined once in mms_instances, none in the program")
