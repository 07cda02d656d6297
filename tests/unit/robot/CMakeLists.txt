datethin_add_unit_test(test_robot_hp6 SOURCES test_hp6.cpp LIBS datethin::robot)
datethin_add_unit_test(test_robot_follower SOURCES test_follower.cpp LIBS datethin::robot)
target_compile_definitions(test_robot_follower PRIVATE DATETHIN_MOTION_DATA_DIR="${CMAKE_SOURCE_DIR}/common/motion/data")
