# session: what a planner session on an arm runs, wherever the arm is (the simulator's trials, the
# ROS planner node, Python): its configuration sections and the arm that plans its own motions.
fruitcover_add_library(session
  SOURCES src/run_config.cpp src/planned_arm.cpp
  DEPS fruitcover::planning fruitcover::robot)

fruitcover_add_test(session_tests
  SOURCES test/run_config_test.cpp
  DEPS fruitcover::session)
