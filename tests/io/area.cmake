# The io unit's tests need nlohmann-json (mms::io): without it the area is not built.
if(MMS_HAVE_IO)
  target_link_libraries(${MMS_TEST_TARGET} PRIVATE mms::io)
else()
  set_target_properties(${MMS_TEST_TARGET} PROPERTIES EXCLUDE_FROM_ALL ON)
endif()
