# planning: samplers, information gain, the global planner and 3D Move to See (the combined
# planner follows). It sees the robot and the cameras only through planning/interfaces.hpp.
fruitcover_add_library(planning
  SOURCES src/information_gain.cpp src/samplers.cpp src/global_planner.cpp src/move_to_see.cpp src/viewpoint_planner.cpp
  DEPS fruitcover::map fruitcover::sensor fruitcover::perception
  PRIVATE_DEPS TBB::tbb)

fruitcover_add_test(planning_tests
  SOURCES test/information_gain_test.cpp test/global_planner_test.cpp test/move_to_see_test.cpp test/viewpoint_planner_test.cpp
  DEPS fruitcover::planning fruitcover::perception fruitcover::scene TBB::tbb)
