# test_optim: the optional pagmo2 / NLopt adapters join the contract battery when CMake finds
# those libraries (MMS_TEST_HAVE_PAGMO / MMS_TEST_HAVE_NLOPT).
mms_link_optimizer_peers(${MMS_TEST_TARGET} MMS_TEST)
