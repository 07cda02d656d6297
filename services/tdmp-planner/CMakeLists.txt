# tdmp-planner: MetaParameters + ArmState in, Trajectory out (Tight DMP, keep-out, re-plan throttle).
# The rules without DDS are a small library so tests/unit/planner_node reaches them.
add_library(tdmp_planner_logic STATIC planner_logic.cpp)
target_include_directories(tdmp_planner_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tdmp_planner_logic PUBLIC datethin::motion datethin::dds PRIVATE datethin::robot datethin::warnings)

add_executable(tdmp-planner main.cpp planner_node.cpp)
target_link_libraries(tdmp-planner PRIVATE tdmp_planner_logic datethin::motion datethin::robot datethin::dds
  datethin::warnings)
# The shipped typical trajectories are found in the source tree by default (config keys override).
target_compile_definitions(tdmp-planner PRIVATE DATETHIN_MOTION_DATA_DIR="${DATETHIN_MOTION_DATA_DIR}")
