datethin_add_unit_test(sensor_fusion_unit_tests
  SOURCES fusion_logic_test.cpp
  LIBS sensor_fusion_core datethin::bunch)
