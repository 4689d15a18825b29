# ros: fruitcover on a real arm through ROS 1. `bridge` (C++20, no ROS) converts between the ROS
# messages, kept as plain C++17 values, and fruitcover's types; the ROS nodes (C++17, because ROS 1
# message headers do not compile as C++20) only fill and read those values. `sim_bridge` is the
# simulator as a robot, for the simulator node; the planner side never links it.
add_subdirectory(bridge)
add_subdirectory(sim_bridge)

# AUTO builds the nodes where Debian's ROS 1 packages are installed; ON requires them (the
# README's test command, which installs them); OFF never builds them.
set(FRUITCOVER_ROS AUTO CACHE STRING "Build the ROS 1 nodes: AUTO, ON or OFF")
set_property(CACHE FRUITCOVER_ROS PROPERTY STRINGS AUTO ON OFF)
if(NOT FRUITCOVER_ROS STREQUAL "OFF")
  # Debian's ROS CMake modules run Debian's python3 (catkin_pkg); another python3 first on PATH
  # (pyenv, a venv) makes find_package(rosbag) fail with "No module named catkin_pkg".
  if(EXISTS /usr/bin/python3)
    set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "python3 for the ROS CMake modules (Debian's)")
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "python3 for the ROS CMake modules (Debian's)")
  endif()
  find_package(roscpp QUIET)
  if(roscpp_FOUND)
    message(STATUS "fruitcover: building the ROS 1 nodes (roscpp ${roscpp_VERSION})")
    add_subdirectory(nodes)
  elseif(FRUITCOVER_ROS STREQUAL "ON")
    message(FATAL_ERROR "FRUITCOVER_ROS=ON but ROS 1 (roscpp) is not installed: run scripts/setup.sh, which installs "
                        "Debian's ROS packages, or configure with -DFRUITCOVER_ROS=OFF")
  else()
    message(STATUS "fruitcover: ROS 1 not installed, the ROS nodes are not built (scripts/setup.sh installs it)")
  endif()
endif()
