datethin_add_unit_test(test_learning
  SOURCES mlp_test.cpp kernel_regression_test.cpp complexity_test.cpp model_file_test.cpp metrics_dataset_test.cpp plot_test.cpp
  LIBS datethin::learning opencv_core opencv_imgcodecs)
target_include_directories(test_learning SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_learning PRIVATE DATETHIN_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
datethin_add_unit_test(test_learning_threads
  SOURCES threads_test.cpp
  LIBS datethin::learning
  LABELS tsan)
target_compile_definitions(test_learning_threads PRIVATE DATETHIN_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
