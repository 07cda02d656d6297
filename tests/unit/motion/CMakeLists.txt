datethin_add_unit_test(test_motion_dmp SOURCES dmp_test.cpp LIBS datethin::motion)
datethin_add_unit_test(test_motion_tdmp SOURCES tdmp_test.cpp LIBS datethin::motion)
target_compile_definitions(test_motion_tdmp PRIVATE
  DATETHIN_MOTION_DATA_DIR="${CMAKE_SOURCE_DIR}/common/motion/data"
  DATETHIN_REFERENCE_DMP_PY="${CMAKE_CURRENT_SOURCE_DIR}/reference_dmp.py")
datethin_add_unit_test(test_motion_reference SOURCES reference_test.cpp LIBS datethin::motion)
target_compile_definitions(test_motion_reference PRIVATE
  DATETHIN_REFERENCE_DMP_PY="${CMAKE_CURRENT_SOURCE_DIR}/reference_dmp.py")
datethin_add_unit_test(test_motion_cut SOURCES cut_approach_test.cpp LIBS datethin::motion)
target_compile_definitions(test_motion_cut PRIVATE DATETHIN_MOTION_DATA_DIR="${CMAKE_SOURCE_DIR}/common/motion/data")
