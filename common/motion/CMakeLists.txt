# datethin::motion: DMP, Tight DMP planner, planner-side safety checks. Pure C++ (Eigen), no DDS.
add_library(datethin_motion
  src/dmp.cpp
  src/similarity.cpp
  src/trajectory.cpp
  src/typical_trajectory.cpp
  src/tdmp.cpp
  src/safety.cpp
  src/offline_plan.cpp
  src/cut_approach.cpp)
add_library(datethin::motion ALIAS datethin_motion)
target_include_directories(datethin_motion PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(datethin_motion PUBLIC Eigen3::Eigen datethin::runtime PRIVATE nlohmann_json::nlohmann_json datethin::warnings)
target_compile_features(datethin_motion PUBLIC cxx_std_20)
# Shipped typical trajectories (thinning approach, throw).
set(DATETHIN_MOTION_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data CACHE INTERNAL "typical trajectories")
