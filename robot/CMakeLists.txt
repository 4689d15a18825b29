# robot: UR5 / UR5e kinematics, bases, workspace, collision and motion planning.
fruitcover_add_library(robot
  SOURCES src/ur_kinematics.cpp src/robot_model.cpp src/workspace.cpp
  DEPS fruitcover::core
  PRIVATE_DEPS TBB::tbb)

fruitcover_add_test(robot_tests
  SOURCES test/ur_kinematics_test.cpp test/robot_model_test.cpp test/workspace_test.cpp
  DEPS fruitcover::robot fruitcover::sensor)
