# arm-sim's bookkeeping without DDS (services/arm-sim/arm_logic.*).
if(TARGET arm_sim_logic)
  datethin_add_unit_test(test_arm_logic SOURCES test_arm_logic.cpp LIBS arm_sim_logic)
endif()
