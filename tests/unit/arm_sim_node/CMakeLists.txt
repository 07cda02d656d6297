# arm-sim's bookkeeping without DDS (services/arm-sim/arm_logic.*).
if(TARGET arm_sim_logic)
  datethin_add_unit_test(test_arm_logic SOURCES arm_logic_test.cpp LIBS arm_sim_logic)
endif()
