datethin_add_unit_test(test_robot_hp6 SOURCES test_hp6.cpp LIBS datethin::robot)
datethin_add_unit_test(test_robot_follower SOURCES test_follower.cpp LIBS datethin::robot)
