datethin_add_unit_test(foxglove_tests
  SOURCES images_test.cpp annotator_test.cpp scene_test.cpp
  LIBS datethin::foxglove datethin::runtime)
