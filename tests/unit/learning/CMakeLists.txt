datethin_add_unit_test(test_learning
  SOURCES test_mlp.cpp test_kernel_regression.cpp test_complexity.cpp test_model_file.cpp test_metrics_dataset.cpp test_plot.cpp
  LIBS datethin::learning opencv_core opencv_imgcodecs)
target_include_directories(test_learning SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(test_learning PRIVATE DATETHIN_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
datethin_add_unit_test(test_learning_threads
  SOURCES test_threads.cpp
  LIBS datethin::learning
  LABELS tsan)
target_compile_definitions(test_learning_threads PRIVATE DATETHIN_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
