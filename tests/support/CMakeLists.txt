# Helpers every test binary may use (header only): the temporary-directory fixture.
add_library(datethin_test_support INTERFACE)
target_include_directories(datethin_test_support INTERFACE include)
target_link_libraries(datethin_test_support INTERFACE GTest::gtest)
