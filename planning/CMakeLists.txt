# planning: samplers, information gain, the global planner, 3D Move to See and the planners by
# name. It sees the robot and the cameras only through planning/interfaces.hpp: no robot, no
# renderer, no scene.
# Every planner is one file under src/planners/ plus one line in src/planners/planners.inc.
file(GLOB planner_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/planners/*.cpp)
fruitcover_add_library(planning
  SOURCES src/information_gain.cpp src/samplers.cpp src/global_planner.cpp src/move_to_see.cpp src/planner_core.cpp
          src/planner_registry.cpp src/viewpoint_planner.cpp src/row_stretches.cpp src/station_views.cpp ${planner_sources}
  DEPS fruitcover::fruits fruitcover::map fruitcover::sensor fruitcover::perception
  PRIVATE_DEPS TBB::tbb)

fruitcover_add_test(planning_tests
  SOURCES test/information_gain_test.cpp test/global_planner_test.cpp test/move_to_see_test.cpp test/viewpoint_planner_test.cpp test/row_stretches_test.cpp
  DEPS fruitcover::planning fruitcover::perception fruitcover::renderer fruitcover::scene TBB::tbb)
