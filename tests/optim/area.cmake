# test_optim: link the optional pagmo2 / NLopt adapters' libraries when CMake finds them, and
# tell the tests (MMS_TEST_HAVE_PAGMO / MMS_TEST_HAVE_NLOPT) to include them in the battery.
if(MMS_WITH_PAGMO)
  find_package(Pagmo QUIET)
  if(TARGET Pagmo::pagmo)
    target_link_libraries(${MMS_TEST_TARGET} PRIVATE Pagmo::pagmo)
    # libpagmo instantiates Eigen's inline allocation functions too: under AddressSanitizer
    # Eigen would switch our copies to its hand-made aligned malloc (offset pointers) while
    # pagmo's copies call plain free -> bad-free. Pin the plain-malloc path (malloc is 16-byte
    # aligned on every platform pagmo supports) so both sides agree, whatever the flags.
    target_compile_definitions(${MMS_TEST_TARGET} PRIVATE MMS_TEST_HAVE_PAGMO=1
      EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endif()
if(MMS_WITH_NLOPT)
  find_package(NLopt QUIET)
  if(TARGET NLopt::nlopt)
    target_link_libraries(${MMS_TEST_TARGET} PRIVATE NLopt::nlopt)
    target_compile_definitions(${MMS_TEST_TARGET} PRIVATE MMS_TEST_HAVE_NLOPT=1)
  endif()
endif()
