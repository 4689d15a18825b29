# ros: fruitcover on a real arm through ROS 1. `bridge` (C++20, no ROS) converts between the ROS
# messages, kept as plain C++17 values, and fruitcover's types; the ROS nodes (C++17, because ROS 1
# message headers do not compile as C++20) only fill and read those values.
add_subdirectory(bridge)
