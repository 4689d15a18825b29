# robot: UR5 / UR5e kinematics, bases, workspace, collision and motion planning.
find_package(ompl REQUIRED)
fruitcover_add_library(robot
  SOURCES src/ur_kinematics.cpp src/robot_model.cpp src/workspace.cpp src/collision.cpp src/motion_planner.cpp
  DEPS fruitcover::map fruitcover::scene
  PRIVATE_DEPS TBB::tbb ${OMPL_LIBRARIES})
target_include_directories(fruitcover_robot SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})

fruitcover_add_test(robot_tests
  SOURCES test/ur_kinematics_test.cpp test/robot_model_test.cpp test/workspace_test.cpp test/collision_test.cpp test/motion_planner_test.cpp
  DEPS fruitcover::robot fruitcover::renderer fruitcover::perception)
