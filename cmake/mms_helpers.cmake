# Helpers for mms's own targets (tests, examples, benchmarks). Nothing here reaches consumers.

# Warnings for our targets only: never put them in the INTERFACE, they would leak to users.
add_library(mms_warnings INTERFACE)
target_compile_options(mms_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${MMS_WERROR}>:-Werror>)

# Where the shared real data live (DEMs): ../shared/data beside the checkout, found at run time.
# A user's clone has none; the tests that need it say so and skip (and fail under CI=true).
set(MMS_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
  "Folder of the shared real data (DEMs) read by tests and examples")

# mms_add_program(name SOURCES... [LIBS ...]) — an executable of ours with warnings on.
function(mms_add_program name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE mms::mms mms_warnings ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    MMS_SHARED_DATA_DIR="${MMS_SHARED_DATA_DIR}"
    MMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()
