datethin_add_unit_test(meta_mapper_tests SOURCES mapping_test.cpp mapper_logic_test.cpp LIBS datethin_meta_mapper datethin::runtime)
target_compile_definitions(meta_mapper_tests PRIVATE DATETHIN_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}" DATETHIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The project's build command for this service names only `meta-mapper` and `topic_tests`; building
# the program builds its unit tests too, so `ctest -L unit -R MetaMapper` never runs a stale binary.
add_dependencies(meta-mapper meta_mapper_tests)
