# Helpers for every test binary (the temporary-directory fixture).
add_subdirectory(support)
# Unit tests: one folder per library or service node under unit/, discovered.
datethin_add_rooms(${CMAKE_CURRENT_SOURCE_DIR}/unit)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/netns/CMakeLists.txt AND TARGET datethin_testkit_chain)
  add_subdirectory(netns)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/containers/CMakeLists.txt)
  add_subdirectory(containers)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/browser/CMakeLists.txt)
  add_subdirectory(browser)
endif()
# The scripts' own logic, on fixtures (label unit).
add_test(NAME scripts_restarts COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/restarts_test.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(scripts_restarts PROPERTIES LABELS unit)
