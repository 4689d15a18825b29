# The simulator as a robot, for the ROS simulator node: links the simulator, which the planner
# side (ros/bridge) never does.
fruitcover_add_library(ros_sim_bridge
  SOURCES src/simulated_cell.cpp
  DEPS fruitcover::ros_bridge
  PRIVATE_DEPS fruitcover::sim fruitcover::renderer fruitcover::scene)

add_library(fruitcover_ros_sim_cxx17_check OBJECT ${CMAKE_CURRENT_BINARY_DIR}/simulated_cell_cxx17_check.cpp)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/simulated_cell_cxx17_check.cpp
     CONTENT "#include \"fruitcover/ros_bridge/simulated_cell.hpp\"\nint fruitcover_ros_sim_cxx17_check() { return 0; }\n")
set_target_properties(fruitcover_ros_sim_cxx17_check PROPERTIES CXX_STANDARD 17 UNITY_BUILD OFF)
target_include_directories(fruitcover_ros_sim_cxx17_check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                                   ${PROJECT_SOURCE_DIR}/ros/bridge/include)
target_link_libraries(fruitcover_ros_sim_cxx17_check PRIVATE fruitcover_options)

fruitcover_add_test(ros_sim_bridge_tests
  SOURCES test/simulated_cell_test.cpp
  DEPS fruitcover::ros_sim_bridge fruitcover::ros_bridge fruitcover::robot opencv_core)
