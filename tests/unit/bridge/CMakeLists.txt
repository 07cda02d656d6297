datethin_add_unit_test(bridge_tests
  SOURCES protocol_test.cpp live_views_test.cpp
  LIBS bridge_core bridge_views)
