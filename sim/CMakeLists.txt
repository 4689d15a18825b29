# sim: the simulator's implementations of the planning interfaces (robot, cameras) and trials.
fruitcover_add_library(sim
  SOURCES src/simulated_robot.cpp src/trial.cpp src/overview.cpp src/environment.cpp
  DEPS fruitcover::session fruitcover::planning fruitcover::robot fruitcover::renderer fruitcover::perception fruitcover::eval
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_imgproc opencv_imgcodecs)

fruitcover_add_test(sim_tests
  SOURCES test/simulated_robot_test.cpp test/overview_test.cpp test/trial_config_test.cpp test/environment_test.cpp
  DEPS fruitcover::sim fruitcover::perception fruitcover::scene)
