# The batch derivative is checked against the scalar one under the benchmarks' flags
# (MMS_NATIVE_ARCH: -march=native lets the compiler contract to FMA differently in the two paths).
target_link_libraries(${MMS_TEST_TARGET} PRIVATE mms_native_arch)
