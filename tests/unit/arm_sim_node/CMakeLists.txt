# arm-sim's logic without DDS entities (services/arm-sim/arm_logic.*, arm_parts.*, arm_checks.*).
if(TARGET arm_sim_logic)
  datethin_add_unit_test(test_arm_parts SOURCES arm_parts_test.cpp LIBS arm_sim_logic)
  datethin_add_unit_test(test_arm_logic SOURCES arm_logic_test.cpp LIBS arm_sim_logic)
endif()
