# The ROS 1 nodes and their message conversions: C++17, because ROS 1 message headers do not
# compile as C++20. They see fruitcover only through the bridge's messages.hpp.
set(ros_packages roscpp rosbag sensor_msgs geometry_msgs trajectory_msgs visualization_msgs std_srvs tf2_ros message_filters)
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

fruitcover_add_test(ros_messages_tests
  SOURCES test/ros_messages_test.cpp
  DEPS fruitcover_ros_messages)
if(TARGET ros_messages_tests)
  set_target_properties(ros_messages_tests PROPERTIES CXX_STANDARD 17)
endif()
