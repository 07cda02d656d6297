datethin_add_unit_test(bunch_generator_unit_tests
  SOURCES node_parts_test.cpp
  LIBS bunch_generator_core)
