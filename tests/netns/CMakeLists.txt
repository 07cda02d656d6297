# The whole chain with the services split over network namespaces (label netns; root only, skips
# otherwise). Not in the topic binary: it makes namespaces, which the fast suites must not need.
add_executable(netns_tests netns_chain_test.cpp)
target_link_libraries(netns_tests PRIVATE datethin_testkit_chain GTest::gtest GTest::gtest_main datethin::warnings)
target_compile_definitions(netns_tests PRIVATE DATETHIN_SOURCE_DIR_DEFAULT="${CMAKE_SOURCE_DIR}")
foreach(_svc recorder bunch-generator sensor-fusion meta-mapper tdmp-planner arm-sim)
  if(TARGET ${_svc})
    add_dependencies(netns_tests ${_svc})
  endif()
endforeach()
gtest_discover_tests(netns_tests
  PROPERTIES LABELS netns TIMEOUT 240
  DISCOVERY_TIMEOUT 60)
