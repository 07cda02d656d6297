datethin_add_unit_test(launcher_tests SOURCES compose_test.cpp LIBS datethin_launcher)
target_compile_definitions(launcher_tests PRIVATE DATETHIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
