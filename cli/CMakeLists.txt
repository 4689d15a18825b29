# cli: the single `fruitcover` executable and its subcommands.
add_executable(fruitcover src/main.cpp src/common.cpp src/scene_info_command.cpp src/render_command.cpp
                          src/export_commands.cpp
                          src/map_command.cpp src/plan_command.cpp src/run_command.cpp src/experiment_commands.cpp
                          src/config_command.cpp src/view_command.cpp)
# Each command file spends most of its compile time on the same header-only CLI11 (Debian's 2.1
# has no compiled mode): two unity batches, one per core on CI's 2 (alone: 500 s, batched: 35 s).
set_target_properties(fruitcover PROPERTIES UNITY_BUILD_BATCH_SIZE 5)
target_link_libraries(fruitcover PRIVATE fruitcover::experiment fruitcover::sim fruitcover::robot fruitcover::map fruitcover::perception fruitcover::renderer fruitcover::sensor fruitcover::scene fruitcover::planning CLI11::CLI11 nlohmann_json::nlohmann_json
                                         fruitcover_options)
# `map --bag` reads rosbags where the ROS 1 nodes are built (ros/nodes: fruitcover_ros_bag).
if(TARGET fruitcover_ros_bag)
  target_link_libraries(fruitcover PRIVATE fruitcover_ros_bag fruitcover::ros_bridge fruitcover::session)
  target_compile_definitions(fruitcover PRIVATE FRUITCOVER_HAVE_ROS_BAG)
endif()

fruitcover_add_test(cli_tests SOURCES test/cli_test.cpp test/config_cli_test.cpp test/bad_input_test.cpp DEPS fruitcover::core nlohmann_json::nlohmann_json)
if(TARGET cli_tests)
  add_dependencies(cli_tests fruitcover)
  target_compile_definitions(cli_tests PRIVATE FRUITCOVER_EXE="$<TARGET_FILE:fruitcover>")
endif()
