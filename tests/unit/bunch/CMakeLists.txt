datethin_add_unit_test(bunch_model_test
  SOURCES distributions_test.cpp table2_test.cpp ground_truth_test.cpp camera_sonar_test.cpp determinism_test.cpp
  LIBS datethin::bunch opencv_imgcodecs)
datethin_add_unit_test(bunch_statistics_test
  SOURCES statistics_test.cpp
  LIBS datethin::bunch)
datethin_add_unit_test(bunch_dataset_threads_test
  SOURCES dataset_threads_test.cpp
  LIBS datethin::bunch
  LABELS tsan)
