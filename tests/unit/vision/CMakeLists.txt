datethin_add_unit_test(vision_test
  SOURCES test_frame.cpp test_geometry.cpp test_accuracy.cpp test_segmentation.cpp test_row_scan.cpp
  LIBS datethin::vision datethin::bunch opencv_imgcodecs)
