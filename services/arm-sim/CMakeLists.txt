# arm-sim: one HP6-class arm (robot::ArmFollower) on the runtime clock; owns the clock with --rate-factor.
# The bookkeeping without DDS is a small library so tests/unit/arm_sim_node reaches it.
add_library(arm_sim_logic STATIC arm_logic.cpp)
target_include_directories(arm_sim_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(arm_sim_logic PUBLIC datethin::robot datethin::runtime datethin::idl
  PRIVATE datethin::warnings)

add_executable(arm-sim main.cpp arm_node.cpp)
target_link_libraries(arm-sim PRIVATE arm_sim_logic datethin::robot datethin::dds datethin::warnings)
