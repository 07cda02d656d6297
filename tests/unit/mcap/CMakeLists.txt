datethin_add_unit_test(mcap_tests
  SOURCES mcap_test.cpp
  LIBS datethin::mcap)
