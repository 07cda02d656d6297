# Topic-level tests: real programs, real topics, each test in its own DDS domain (DomainLease).
add_library(datethin_testkit STATIC kit/process.cpp)
target_include_directories(datethin_testkit PUBLIC kit)
target_link_libraries(datethin_testkit PUBLIC datethin::dds datethin_test_support PRIVATE datethin::warnings)
# Where the programs and the loopback config are; the environment may override both.
target_compile_definitions(datethin_testkit PRIVATE
  DATETHIN_BIN_DIR_DEFAULT="${CMAKE_BINARY_DIR}/bin"
  DATETHIN_SOURCE_DIR_DEFAULT="${CMAKE_SOURCE_DIR}")

# Programs the tests start; built before the tests run.
set(DATETHIN_TOPIC_TEST_PROGRAMS datethin-topic datethin-launch)
foreach(_program datethin-live-feed datethin-bridge)
  if(TARGET ${_program})
    list(APPEND DATETHIN_TOPIC_TEST_PROGRAMS ${_program})
  endif()
endforeach()
set(DATETHIN_SERVICE_PROGRAMS "")
foreach(_svc recorder bunch-generator sensor-fusion meta-mapper tdmp-planner arm-sim)
  if(TARGET ${_svc})
    list(APPEND DATETHIN_TOPIC_TEST_PROGRAMS ${_svc})
    list(APPEND DATETHIN_SERVICE_PROGRAMS ${_svc})
  endif()
endforeach()
# Domain libraries some topic tests use to build inputs (e.g. rendered frames) or references; the
# whole-chain test (main_job_test.cpp) also runs the services' pure logic as its offline path; the
# learned mapping it runs as the datethin-learn program, as a user does.
set(DATETHIN_TOPIC_TEST_LIBS "")
foreach(_lib datethin_bunch datethin_vision bunch_generator_core arm_sim_logic datethin_robot)
  if(TARGET ${_lib})
    list(APPEND DATETHIN_TOPIC_TEST_LIBS ${_lib})
  endif()
endforeach()
# The whole-chain run and check (kit/chain.hpp), shared by main_job_test.cpp and tests/netns.
add_library(datethin_testkit_chain STATIC kit/chain.cpp)
target_link_libraries(datethin_testkit_chain PUBLIC datethin_testkit
  PRIVATE datethin::recording ${DATETHIN_TOPIC_TEST_LIBS} GTest::gtest GTest::gmock datethin::warnings)
string(REPLACE ";" "," _programs "${DATETHIN_TOPIC_TEST_PROGRAMS}")
string(REPLACE ";" "," _services "${DATETHIN_SERVICE_PROGRAMS}")

# Every *_test.cpp here joins the one topic-level test binary.
file(GLOB _topic_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# Except the fault tests (label faults, below): a kill -9 mid-batch per service, minutes in all.
list(FILTER _topic_test_sources EXCLUDE REGEX "/fault_test\\.cpp$")
# And the load test (below): it must have the machine to itself.
list(FILTER _topic_test_sources EXCLUDE REGEX "/load_test\\.cpp$")
# And the MCAP reader tests (below): they need only the recorder and Node, not the whole stack.
list(FILTER _topic_test_sources EXCLUDE REGEX "/mcap_export_test\\.cpp$")
# And the bridge's client tests (below): the bridge and Node.
list(FILTER _topic_test_sources EXCLUDE REGEX "/bridge_test\\.cpp$")
add_executable(topic_tests ${_topic_test_sources})
target_link_libraries(topic_tests PRIVATE datethin_testkit datethin_testkit_chain datethin::recording ${DATETHIN_TOPIC_TEST_LIBS} GTest::gtest GTest::gmock GTest::gtest_main datethin::warnings)
target_compile_definitions(topic_tests PRIVATE DATETHIN_PROGRAMS="${_programs}" DATETHIN_SERVICES="${_services}"
  DATETHIN_MOTION_DATA_DIR="${CMAKE_SOURCE_DIR}/common/motion/data" DATETHIN_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(topic_tests ${DATETHIN_TOPIC_TEST_PROGRAMS})
# Offline programs some topic tests run (no DDS, so not in the --help/--domain list above).
foreach(_offline datethin-report datethin-learn)
  if(TARGET ${_offline})
    add_dependencies(topic_tests ${_offline})
  endif()
endforeach()
# The DDS Security tests' CA, identities and signed policies, made once per build by the shipped
# script from the shipped grants table (again whenever either, or the compose list, changes).
set(DATETHIN_TEST_SECURITY_DIR ${CMAKE_BINARY_DIR}/security-test)
add_custom_command(OUTPUT ${DATETHIN_TEST_SECURITY_DIR}/identities/operator/security.xml
  COMMAND bash ${CMAKE_SOURCE_DIR}/deploy/security/make-security.sh ${DATETHIN_TEST_SECURITY_DIR}
  COMMAND ${CMAKE_COMMAND} -E touch ${DATETHIN_TEST_SECURITY_DIR}/identities/operator/security.xml
  DEPENDS ${CMAKE_SOURCE_DIR}/deploy/security/make-security.sh ${CMAKE_SOURCE_DIR}/deploy/security/topics-per-service
          ${CMAKE_SOURCE_DIR}/deploy/docker-compose.yml
  COMMENT "DDS Security material for the topic tests (deploy/security/make-security.sh)")
add_custom_target(datethin_test_security DEPENDS ${DATETHIN_TEST_SECURITY_DIR}/identities/operator/security.xml)
add_dependencies(topic_tests datethin_test_security)
target_compile_definitions(topic_tests PRIVATE DATETHIN_TEST_SECURITY_DIR="${DATETHIN_TEST_SECURITY_DIR}")

gtest_discover_tests(topic_tests
  PROPERTIES LABELS topic TIMEOUT 120
  DISCOVERY_TIMEOUT 60)

# Faults (label faults, scripts/test-faults.sh): one service killed with SIGKILL in the middle of a
# batch run through the launcher, one test per service (docs/services.md, Faults and restarts).
add_executable(fault_tests fault_test.cpp)
target_link_libraries(fault_tests PRIVATE datethin_testkit datethin_testkit_chain datethin::recording GTest::gtest GTest::gmock
  GTest::gtest_main datethin::warnings)
add_dependencies(fault_tests ${DATETHIN_TOPIC_TEST_PROGRAMS})
gtest_discover_tests(fault_tests
  PROPERTIES LABELS faults TIMEOUT 150
  DISCOVERY_TIMEOUT 60)

# Load (label topic, run alone): ten times the nominal frame rate saturates both cores; beside
# another stack test its frames are lost for want of CPU, not for a fault of the stack.
add_executable(load_tests load_test.cpp)
target_link_libraries(load_tests PRIVATE datethin_testkit datethin::recording GTest::gtest GTest::gtest_main
  datethin::warnings)
add_dependencies(load_tests ${DATETHIN_TOPIC_TEST_PROGRAMS})
gtest_discover_tests(load_tests
  PROPERTIES LABELS topic TIMEOUT 200 RUN_SERIAL TRUE
  DISCOVERY_TIMEOUT 60)

# MCAP files against third-party readers (label topic): the recorder's export, read by the MCAP
# project's own reader and Foxglove's IDL decoder in Node (tests/node, installed by npm ci).
add_executable(mcap_reader_tests mcap_export_test.cpp)
target_link_libraries(mcap_reader_tests PRIVATE datethin_testkit datethin::recording GTest::gtest
  GTest::gmock GTest::gtest_main datethin::warnings)
add_dependencies(mcap_reader_tests recorder)
gtest_discover_tests(mcap_reader_tests
  PROPERTIES LABELS topic TIMEOUT 120
  DISCOVERY_TIMEOUT 60)

# The Foxglove WebSocket bridge against Foxglove's own client library in Node (label topic).
if(TARGET datethin-bridge)
  add_executable(bridge_client_tests bridge_test.cpp)
  target_link_libraries(bridge_client_tests PRIVATE datethin_testkit GTest::gtest GTest::gmock
    GTest::gtest_main nlohmann_json::nlohmann_json datethin::warnings)
  add_dependencies(bridge_client_tests datethin-bridge)
  gtest_discover_tests(bridge_client_tests
    PROPERTIES LABELS topic TIMEOUT 120
    DISCOVERY_TIMEOUT 60)
endif()
