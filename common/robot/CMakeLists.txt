# datethin::robot: HP6-class kinematics, IK, the arm follower, cut scoring, ball flight and the offline
# throw. Pure C++, no DDS.
add_library(datethin_robot
  src/hp6.cpp
  src/arm_follower.cpp
  src/cut_score.cpp
  src/flight.cpp
  src/throw_sim.cpp)
add_library(datethin::robot ALIAS datethin_robot)
target_include_directories(datethin_robot PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# The follower consumes motion::Trajectory; motion does not depend on robot.
target_link_libraries(datethin_robot PUBLIC datethin::motion Eigen3::Eigen PRIVATE datethin::warnings)
target_compile_features(datethin_robot PUBLIC cxx_std_20)
