# test_testing: the contract kits' own tests. The plug-in examples run as smoke tests here (only
# when they are built): a user's dynamics model and a user's optimizer, each through the kit and
# then flown in control::Nmpc + mission::ClosedLoop; each must exit 0.
if(custom_dynamics IN_LIST MMS_BUILT_EXAMPLES)
  add_test(NAME "testing: custom_dynamics example flies a user's model"
    COMMAND custom_dynamics --duration-s 25 --out ${CMAKE_CURRENT_BINARY_DIR}/out/custom_dynamics)
endif()
if(custom_optimizer IN_LIST MMS_BUILT_EXAMPLES)
  add_test(NAME "testing: custom_optimizer example flies with a user's optimizer"
    COMMAND custom_optimizer --duration-s 25 --out ${CMAKE_CURRENT_BINARY_DIR}/out/custom_optimizer)
endif()
