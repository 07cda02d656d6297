datethin_add_unit_test(dds_tests
  SOURCES json_test.cpp qos_test.cpp raw_test.cpp shutdown_test.cpp sequence_gaps_test.cpp
  LIBS datethin::dds)
