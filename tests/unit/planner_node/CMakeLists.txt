# tdmp-planner's rules without DDS (services/tdmp-planner/planner_logic.*).
if(TARGET tdmp_planner_logic)
  datethin_add_unit_test(test_planner_logic SOURCES test_planner_logic.cpp LIBS tdmp_planner_logic)
endif()
