fruitcover_add_library(ros_bridge
  SOURCES src/convert.cpp
  DEPS fruitcover::robot fruitcover::map fruitcover::sensor
  PRIVATE_DEPS opencv_core)

# messages.hpp is what the C++17 ROS nodes include: it must compile as C++17 with nothing of fruitcover.
add_library(fruitcover_ros_messages_cxx17_check OBJECT ${CMAKE_CURRENT_BINARY_DIR}/messages_cxx17_check.cpp)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/messages_cxx17_check.cpp
     CONTENT "#include \"fruitcover/ros_bridge/messages.hpp\"\nint fruitcover_ros_messages_cxx17_check() { return 0; }\n")
set_target_properties(fruitcover_ros_messages_cxx17_check PROPERTIES CXX_STANDARD 17 UNITY_BUILD OFF)
target_include_directories(fruitcover_ros_messages_cxx17_check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fruitcover_ros_messages_cxx17_check PRIVATE fruitcover_options)

fruitcover_add_test(ros_bridge_tests
  SOURCES test/convert_test.cpp
  DEPS fruitcover::ros_bridge opencv_core)
