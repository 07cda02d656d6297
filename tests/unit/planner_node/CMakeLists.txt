# tdmp-planner's rules and policy without DDS (services/tdmp-planner/planner_logic.*,
# planner_policy.*).
if(TARGET tdmp_planner_logic)
  datethin_add_unit_test(test_planner_logic SOURCES planner_logic_test.cpp LIBS tdmp_planner_logic)
  target_compile_definitions(test_planner_logic PRIVATE DATETHIN_MOTION_DATA_DIR="${CMAKE_SOURCE_DIR}/common/motion/data")
  datethin_add_unit_test(test_planner_policy SOURCES planner_policy_test.cpp LIBS tdmp_planner_logic)
  target_compile_definitions(test_planner_policy PRIVATE DATETHIN_MOTION_DATA_DIR="${CMAKE_SOURCE_DIR}/common/motion/data")
endif()
