datethin_add_unit_test(recording_tests
  SOURCES bad_files_test.cpp mcap_recording_test.cpp
  LIBS datethin::recording)
target_compile_definitions(recording_tests PRIVATE DATETHIN_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}")
