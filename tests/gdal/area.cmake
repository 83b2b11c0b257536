# test_gdal: the GeoTIFF / GDAL raster reader (mms::gdal) when CMake finds GDAL; without it the
# area checks that a .tif is refused with the line that says how to enable it.
if(MMS_HAVE_GDAL)
  target_link_libraries(${MMS_TEST_TARGET} PRIVATE mms::gdal)
endif()
