# tdmp-planner's rules without DDS (services/tdmp-planner/planner_logic.*).
if(TARGET tdmp_planner_logic)
  datethin_add_unit_test(test_planner_logic SOURCES planner_logic_test.cpp LIBS tdmp_planner_logic)
  target_compile_definitions(test_planner_logic PRIVATE DATETHIN_MOTION_DATA_DIR="${CMAKE_SOURCE_DIR}/common/motion/data")
endif()
