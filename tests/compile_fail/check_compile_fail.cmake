# Runs one compile-fail case (ctest: cmake -P this file): the program must NOT compile, and the
# first lines of the diagnostic must name the expected concept (not merely list it among a
# candidate's constraints). Inputs: CXX, CXX_ID (GNU/Clang), SOURCE, INCLUDES ("|"-separated),
# CONCEPT. Prints the first error line and the line naming the concept (for the closing note).
cmake_minimum_required(VERSION 3.25)
set(MMS_CF_LINES 20) # "the first lines": every case names its concept well within these

string(REPLACE "|" ";" _incs "${INCLUDES}")
set(_args -std=c++20 -fsyntax-only -fdiagnostics-color=never)
if(CXX_ID MATCHES "Clang")
  list(APPEND _args -fno-caret-diagnostics)
else()
  list(APPEND _args -fno-diagnostics-show-caret)
endif()
foreach(_i IN LISTS _incs)
  list(APPEND _args -I${_i})
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -E env LC_ALL=C ${CXX} ${_args} ${SOURCE}
  RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
if(_rc EQUAL 0)
  message(FATAL_ERROR "${SOURCE} compiled: the mistake it contains must be rejected")
endif()

# The first MMS_CF_LINES lines of the diagnostic.
set(_head "")
set(_rest "${_out}${_err}")
foreach(_k RANGE 1 ${MMS_CF_LINES})
  string(FIND "${_rest}" "\n" _nl)
  if(_nl LESS 0)
    string(APPEND _head "${_rest}")
    break()
  endif()
  math(EXPR _nl1 "${_nl} + 1")
  string(SUBSTRING "${_rest}" 0 ${_nl1} _line)
  string(SUBSTRING "${_rest}" ${_nl1} -1 _rest)
  string(APPEND _head "${_line}")
endforeach()

# Naming the concept: g++ "satisfaction of 'C<...>'" / a single "requires C<...>" / a
# static_assert message; clang "does not satisfy 'C'" / "'C<...>' evaluated to false".
set(_c "${CONCEPT}")
set(_named "(satisfaction of '(mms::[a-z]+::)?${_c}<|requires +${_c}<|does not satisfy '${_c}'|'${_c}<[^'\n]*>' evaluated to false|static assertion failed: [^\n]*${_c}|static_assert failed[^\n]*\"[^\n]*${_c})")
string(REGEX MATCH "[^\n]*error[^\n]*" _first_error "${_head}")
string(REGEX MATCH "[^\n]*${_named}[^\n]*" _naming "${_head}")
if(NOT _naming)
  message(FATAL_ERROR "${SOURCE}: rejected, but the first ${MMS_CF_LINES} diagnostic lines do not name "
    "concept ${CONCEPT}:\n${_head}")
endif()
message(STATUS "first error: ${_first_error}")
message(STATUS "names ${CONCEPT}: ${_naming}")
