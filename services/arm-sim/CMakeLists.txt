# arm-sim: one HP6-class arm (robot::ArmFollower) on the runtime clock; owns the clock with --rate-factor.
# The logic without DDS entities (arm_logic, its parts and input checks) is a library so
# tests/unit/arm_sim_node reaches it; the node and main are the program.
add_library(arm_sim_logic STATIC arm_parts.cpp arm_checks.cpp arm_logic.cpp)
target_include_directories(arm_sim_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_sim_logic PUBLIC datethin::robot datethin::runtime datethin::idl
  datethin::dds PRIVATE datethin::warnings)

add_executable(arm-sim main.cpp arm_node.cpp)
target_link_libraries(arm-sim PRIVATE arm_sim_logic datethin::robot datethin::dds datethin::warnings)
