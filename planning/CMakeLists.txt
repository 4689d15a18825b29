# planning: samplers, information gain and the global planner (3D Move to See and the combined
# planner follow). It sees the robot and the cameras only through planning/interfaces.hpp.
fruitcover_add_library(planning
  SOURCES src/information_gain.cpp src/samplers.cpp src/global_planner.cpp
  DEPS fruitcover::map fruitcover::sensor
  PRIVATE_DEPS TBB::tbb)

fruitcover_add_test(planning_tests
  SOURCES test/information_gain_test.cpp test/global_planner_test.cpp
  DEPS fruitcover::planning fruitcover::perception fruitcover::scene TBB::tbb)
