datethin_add_unit_test(runtime_tests
  SOURCES config_test.cpp clock_test.cpp validate_test.cpp partition_test.cpp
  LIBS datethin::runtime)
