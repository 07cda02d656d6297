# tdmp-planner: MetaParameters + ArmState in, Trajectory out (Tight DMP, keep-out, re-plan throttle).
# The rules and the policy without DDS entities (planner_logic.*, planner_policy.*) are a small
# library so tests/unit/planner_node reaches them; datethin::dds only for its sample helpers and
# checks (find_non_finite, check_arm_state).
add_library(tdmp_planner_logic STATIC planner_logic.cpp planner_policy.cpp)
target_include_directories(tdmp_planner_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tdmp_planner_logic PUBLIC datethin::motion datethin::dds PRIVATE datethin::robot datethin::warnings)
# The shipped typical trajectories are found in the source tree by default (config keys override).
target_compile_definitions(tdmp_planner_logic PRIVATE DATETHIN_MOTION_DATA_DIR="${DATETHIN_MOTION_DATA_DIR}")

add_executable(tdmp-planner main.cpp planner_node.cpp)
target_link_libraries(tdmp-planner PRIVATE tdmp_planner_logic datethin::motion datethin::robot datethin::dds
  datethin::warnings)
