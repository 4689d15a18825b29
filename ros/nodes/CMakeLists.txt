# The ROS 1 nodes and their message conversions: C++17, because ROS 1 message headers do not
# compile as C++20. They see fruitcover only through the bridge's messages.hpp.
set(ros_packages roscpp rosbag std_msgs rosgraph_msgs sensor_msgs geometry_msgs trajectory_msgs visualization_msgs std_srvs
                 tf2 tf2_msgs tf2_ros message_filters)
set(ros_include_dirs)
set(ros_libraries)
foreach(package ${ros_packages})
  find_package(${package} REQUIRED)
  list(APPEND ros_include_dirs ${${package}_INCLUDE_DIRS})
  list(APPEND ros_libraries ${${package}_LIBRARIES})
endforeach()
list(REMOVE_DUPLICATES ros_include_dirs)

add_library(fruitcover_ros_messages STATIC src/ros_messages.cpp)
set_target_properties(fruitcover_ros_messages PROPERTIES CXX_STANDARD 17 UNITY_BUILD OFF)
target_include_directories(fruitcover_ros_messages PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/ros/bridge/include)
target_include_directories(fruitcover_ros_messages SYSTEM PUBLIC ${ros_include_dirs})
target_link_libraries(fruitcover_ros_messages PUBLIC ${ros_libraries} PRIVATE fruitcover_options)

# Recorded RGB-D observations for `fruitcover map --bag` (the C++20 command line includes only
# its C++17-clean header, include/fruitcover/ros_nodes/rgbd_bag.hpp).
add_library(fruitcover_ros_bag STATIC src/rgbd_bag.cpp)
set_target_properties(fruitcover_ros_bag PROPERTIES CXX_STANDARD 17 UNITY_BUILD OFF)
target_include_directories(fruitcover_ros_bag PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/ros/bridge/include)
target_link_libraries(fruitcover_ros_bag PRIVATE fruitcover_ros_messages fruitcover_options)

# The nodes: C++17 sources on the bridge's C++17-clean facades.
add_executable(fruitcover_ros_planner src/planner_node.cpp)
set_target_properties(fruitcover_ros_planner PROPERTIES CXX_STANDARD 17 UNITY_BUILD OFF)
target_link_libraries(fruitcover_ros_planner PRIVATE fruitcover_ros_messages fruitcover::ros_bridge fruitcover_options)

add_executable(fruitcover_ros_sim src/sim_node.cpp)
set_target_properties(fruitcover_ros_sim PROPERTIES CXX_STANDARD 17 UNITY_BUILD OFF)
target_link_libraries(fruitcover_ros_sim PRIVATE fruitcover_ros_messages fruitcover::ros_sim_bridge fruitcover_options)

fruitcover_add_test(ros_messages_tests
  SOURCES test/ros_messages_test.cpp test/rgbd_bag_test.cpp
  DEPS fruitcover_ros_messages fruitcover_ros_bag)
if(TARGET ros_messages_tests)
  set_target_properties(ros_messages_tests PROPERTIES CXX_STANDARD 17)
endif()

# End to end over a real roscore (each runs once, serially: they time the planner's steps).
# The closed loop: a paper-1 trial of 30 s plan duration over ROS against the same trial
# in-process, and the recorded bag replayed with `fruitcover map --bag` (same map as live).
add_test(NAME ros_closed_loop
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/closed_loop_test.py
                 --planner $<TARGET_FILE:fruitcover_ros_planner> --sim $<TARGET_FILE:fruitcover_ros_sim>
                 --cli $<TARGET_FILE:fruitcover>)
set_tests_properties(ros_closed_loop PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE LABELS "ros;e2e")

# docs/ros.md's walk-through, run as it stands, with the simulator node as the robot.
add_test(NAME ros_docs_walkthrough
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/docs_walkthrough_test.py
                 --doc ${PROJECT_SOURCE_DIR}/docs/ros.md --build ${PROJECT_BINARY_DIR})
set_tests_properties(ros_docs_walkthrough PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE LABELS "ros;e2e")
