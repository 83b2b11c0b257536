# Helpers for mms's own targets (tests, examples, benchmarks). Nothing here reaches consumers.

# Warnings for our targets only: never put them in the INTERFACE, they would leak to users.
add_library(mms_warnings INTERFACE)
target_compile_options(mms_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${MMS_WERROR}>:-Werror>)

# g++'s garbage collector: it collects first when its heap reaches ggc-min-heapsize (128 MB
# where the machine has >= 1 GB) and again as the heap grows, and a heavy test object's heap of
# Eigen and mms instantiations is 1.5-3 GB. With 1 GB it collects once or not at all: 2-9 % of a
# heavy object's core-seconds (release and asan test_control, tsan test_optim, the mission
# program, each compiled beside its baseline; docs/testing.md), the code the same (the objects
# differ only in the flag recorded in the debug info's producer string), peak memory +0.1-0.5 GB
# a compile. MMS_GCC_GC_HEAP_MB=0 keeps g++'s default on a machine short of memory. Our targets
# only (linked through mms_warnings), never mms::mms: a user's build flags are the user's.
set(MMS_GCC_GC_HEAP_MB 1024 CACHE STRING "g++ --param ggc-min-heapsize for mms's own targets, in MB (0: g++'s default)")
if(NOT MMS_GCC_GC_HEAP_MB MATCHES "^[0-9]+$")
  message(FATAL_ERROR "MMS_GCC_GC_HEAP_MB must be a whole number of MB (0: g++'s default), got '${MMS_GCC_GC_HEAP_MB}'")
endif()
add_library(mms_compile_memory INTERFACE)
if(MMS_GCC_GC_HEAP_MB GREATER 0 AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  math(EXPR _mms_gc_heap_kb "${MMS_GCC_GC_HEAP_MB} * 1024")
  target_compile_options(mms_compile_memory INTERFACE --param=ggc-min-heapsize=${_mms_gc_heap_kb})
endif()
target_link_libraries(mms_warnings INTERFACE mms_compile_memory)

# MMS_NATIVE_ARCH (opt-in): compile the targets that link mms_native_arch (the benchmarks, the
# dynamics tests that check the batch path against the scalar one under the same flags) for this
# machine's CPU. Never part of mms::mms or the installed package: a header-only library must not
# decide its users' target ISA, and a -march=native binary may not run on another machine.
option(MMS_NATIVE_ARCH "Compile mms's benchmarks (and the dynamics tests) with -march=native" OFF)
add_library(mms_native_arch INTERFACE)
if(MMS_NATIVE_ARCH)
  # GCC 12 warns (maybe-)uninitialized and array-bounds inside its own avx512fintrin.h when it
  # inlines Eigen's AVX-512 packet code (GEMM packing, Vector4d loads): false positives that
  # -Werror would turn into failures. Only these targets, only under this option.
  target_compile_options(mms_native_arch INTERFACE -march=native
    "$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized;-Wno-uninitialized;-Wno-array-bounds>")
endif()

# Where the shared real data live (DEMs): ../shared/data beside the checkout, found at run time.
# A user's clone has none; the tests that need it say so and skip (and fail under CI=true).
set(MMS_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
  "Folder of the shared real data (DEMs) read by tests and examples")

# The checkout's absolute paths reach our programs through one generated header
# (mms_build_paths.hpp: MMS_SHARED_DATA_DIR, MMS_SOURCE_DIR), not through -D flags: a -D with an
# absolute path changes every compile command, so ccache could never reuse an object compiled in
# another clone of the repository (CI builds a fresh clone). Only the files that include the
# header are recompiled when the checkout moves.
configure_file(${CMAKE_CURRENT_LIST_DIR}/mms_build_paths.hpp.in
  ${PROJECT_BINARY_DIR}/generated/mms_build_paths.hpp @ONLY)

# The heavy template specializations our programs share (the Aerosonde's lane kernels, its NMPC,
# the GA, trim, KA*), compiled once per configuration: src/instances/extern_templates.hpp lists
# them, src/instances/<unit>.cpp instantiates them, and every mms_add_program target sees the list
# as `extern template` through a force-include and links this library. Internal only: the
# installed headers and mms::mms are unchanged, the library is never installed, and nothing
# builds it unless one of our programs links it. MMS_EXTERN_TEMPLATES=OFF: every program
# instantiates its own copies again (same results: the same code, compiled more often).
option(MMS_EXTERN_TEMPLATES "Compile the shared heavy template specializations once (src/instances/)" ON)
set(MMS_INSTANCES_HEADER ${PROJECT_SOURCE_DIR}/src/instances/extern_templates.hpp)
if(MMS_EXTERN_TEMPLATES AND (MMS_BUILD_TESTS OR MMS_BUILD_EXAMPLES OR MMS_BUILD_BENCH OR MMS_BUILD_FUZZERS))
  add_library(mms_instances STATIC EXCLUDE_FROM_ALL
    ${PROJECT_SOURCE_DIR}/src/instances/dynamics.cpp ${PROJECT_SOURCE_DIR}/src/instances/optim.cpp
    ${PROJECT_SOURCE_DIR}/src/instances/control.cpp ${PROJECT_SOURCE_DIR}/src/instances/planning.cpp)
  target_link_libraries(mms_instances PUBLIC mms::mms PRIVATE mms_warnings)
endif()
# A target built with flags that change the instantiated code (MMS_NATIVE_ARCH's -march=native:
# other lane widths; pagmo's EIGEN_MALLOC_ALREADY_ALIGNED) must not call the shared copies: it
# defines MMS_NO_EXTERN_TEMPLATES (the list is then empty) and instantiates its own.
if(MMS_NATIVE_ARCH)
  target_compile_definitions(mms_native_arch INTERFACE MMS_NO_EXTERN_TEMPLATES)
endif()

# mms_add_program(name SOURCES... [LIBS ...] [OWN_INSTANCES]) — an executable of ours with
# warnings on, calling the shared specializations of mms_instances (above) unless OWN_INSTANCES
# (a target compiled with its own instrumentation, e.g. the libFuzzer targets).
function(mms_add_program name)
  cmake_parse_arguments(ARG "OWN_INSTANCES" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE mms::mms mms_warnings ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_BINARY_DIR}/generated)
  if(MMS_EXTERN_TEMPLATES AND NOT ARG_OWN_INSTANCES)
    target_compile_options(${name} PRIVATE "SHELL:-include ${MMS_INSTANCES_HEADER}")
    target_link_libraries(${name} PRIVATE mms_instances)
  endif()
endfunction()

# mms_link_optimizer_peers(target PREFIX) — link pagmo2 and NLopt to `target` when CMake finds them
# (options MMS_WITH_PAGMO / MMS_WITH_NLOPT) and define PREFIX_HAVE_PAGMO / PREFIX_HAVE_NLOPT so
# the code that uses the optional adapters in mms/optim/adapters/ is compiled in.
function(mms_link_optimizer_peers target prefix)
  if(MMS_WITH_PAGMO)
    find_package(Pagmo QUIET)
    if(TARGET Pagmo::pagmo)
      # libpagmo instantiates Eigen's inline allocation functions too: under AddressSanitizer
      # Eigen would switch our copies to its hand-made aligned malloc (offset pointers) while
      # pagmo's copies call plain free -> bad-free. Pin the plain-malloc path (malloc is 16-byte
      # aligned on every platform pagmo supports) so both sides agree, whatever the flags.
      target_link_libraries(${target} PRIVATE Pagmo::pagmo)
      target_compile_definitions(${target} PRIVATE ${prefix}_HAVE_PAGMO=1
        EIGEN_MALLOC_ALREADY_ALIGNED=1 MMS_NO_EXTERN_TEMPLATES)
    endif()
  endif()
  if(MMS_WITH_NLOPT)
    find_package(NLopt QUIET)
    if(TARGET NLopt::nlopt)
      target_link_libraries(${target} PRIVATE NLopt::nlopt)
      target_compile_definitions(${target} PRIVATE ${prefix}_HAVE_NLOPT=1)
    endif()
  endif()
endfunction()

# MMS_BUILT_EXAMPLES: the example programs this tree builds (examples/<name>.cpp), every one unless
# MMS_EXAMPLES_ONLY lists some (the clang preset: `mission`, the one the cross-compiler replay
# compares; docs/testing.md says what each stage proves). A test that runs an example is
# registered only where it is built: `if(<name> IN_LIST MMS_BUILT_EXAMPLES)`.
set(MMS_EXAMPLES_ONLY "" CACHE STRING "Build only these examples (a ;-list of names; empty: every example)")
set(MMS_BUILT_EXAMPLES "")
if(MMS_BUILD_EXAMPLES)
  file(GLOB _mms_example_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*.cpp)
  foreach(_src IN LISTS _mms_example_sources)
    get_filename_component(_name ${_src} NAME_WE)
    if(NOT MMS_EXAMPLES_ONLY OR _name IN_LIST MMS_EXAMPLES_ONLY)
      list(APPEND MMS_BUILT_EXAMPLES ${_name})
    endif()
  endforeach()
  foreach(_name IN LISTS MMS_EXAMPLES_ONLY)
    if(NOT _name IN_LIST MMS_BUILT_EXAMPLES)
      message(FATAL_ERROR "MMS_EXAMPLES_ONLY names '${_name}': no examples/${_name}.cpp")
    endif()
  endforeach()
endif()
