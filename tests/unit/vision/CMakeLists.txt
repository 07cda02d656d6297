datethin_add_unit_test(vision_test
  SOURCES frame_test.cpp geometry_test.cpp accuracy_test.cpp segmentation_test.cpp row_scan_test.cpp
  LIBS datethin::vision datethin::bunch opencv_imgcodecs)
# The segmentation references once more with the 128-bit colour kernel: the CPUs here have AVX2,
# so without this the baseline kernel would never run in a test.
gtest_discover_tests(vision_test TEST_PREFIX "sse2:" TEST_FILTER "Segmentation.*:ColourKernel.*"
  PROPERTIES LABELS unit ENVIRONMENT "DATETHIN_CPU_DISABLE=AVX2" DISCOVERY_TIMEOUT 60)
