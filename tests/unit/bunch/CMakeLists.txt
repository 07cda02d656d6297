datethin_add_unit_test(bunch_model_test
  SOURCES test_distributions.cpp test_table2.cpp test_ground_truth.cpp test_camera_sonar.cpp test_determinism.cpp
  LIBS datethin::bunch opencv_imgcodecs)
datethin_add_unit_test(bunch_statistics_test
  SOURCES test_statistics.cpp
  LIBS datethin::bunch)
datethin_add_unit_test(bunch_dataset_threads_test
  SOURCES test_dataset_threads.cpp
  LIBS datethin::bunch
  LABELS tsan)
