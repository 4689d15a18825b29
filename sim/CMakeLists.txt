# sim: the simulator's implementations of the planning interfaces (robot, cameras); trials follow.
fruitcover_add_library(sim
  SOURCES src/simulated_robot.cpp
  DEPS fruitcover::planning fruitcover::robot fruitcover::sensor)

fruitcover_add_test(sim_tests
  SOURCES test/simulated_robot_test.cpp
  DEPS fruitcover::sim fruitcover::perception fruitcover::scene)
