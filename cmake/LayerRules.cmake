# What each library may link, directly or through others. The layers follow the data's way
# (core → outputs → scene → sensor → perception → map → robot → planning → eval → session → sim → experiment → cli);
# a layer reaches only layers below it, and only those it uses. The `layering` test compares these
# rules with the link closure CMake computes for every target (layers.txt in the build folder).

set(FRUITCOVER_LAYERS core outputs scene sensor renderer perception map robot planning statistics eval session sim experiment ros_bridge ros_sim_bridge)

# fruitcover layers each layer may reach.
set(allowed_core "")
set(allowed_outputs core)
set(allowed_scene core)
set(allowed_sensor core)
set(allowed_renderer core scene sensor)
set(allowed_perception core sensor)
set(allowed_map core)
set(allowed_robot core scene map)
set(allowed_planning core sensor perception map)
set(allowed_statistics "")
set(allowed_eval core outputs scene map)
set(allowed_session core scene sensor perception map robot planning)
set(allowed_sim core outputs scene sensor renderer perception map robot planning eval session)
set(allowed_experiment core outputs statistics)
set(allowed_ros_bridge core outputs scene sensor perception map robot planning eval session)
set(allowed_ros_sim_bridge core outputs scene sensor renderer perception map robot planning eval session sim ros_bridge)

# Third-party libraries a layer must not reach (the simulator's and the map's heavy ones).
set(simulator_libraries embree assimp tinyxml2 stb)
set(forbidden_core ${simulator_libraries} octomap opencv_core ompl tbb)
set(forbidden_outputs ${simulator_libraries} octomap opencv_core ompl tbb)
set(forbidden_sensor ${simulator_libraries} octomap ompl)
set(forbidden_perception ${simulator_libraries} octomap ompl)
set(forbidden_map ${simulator_libraries} opencv_core ompl)
set(forbidden_robot embree opencv_core)
set(forbidden_planning ${simulator_libraries} ompl)
# A session runs on a real arm too: no renderer (Embree) and no simulator.
set(forbidden_session embree)
set(forbidden_ros_bridge embree)
set(forbidden_statistics ${simulator_libraries} octomap opencv_core ompl tbb yaml-cpp)
set(forbidden_experiment ${simulator_libraries} octomap opencv_core ompl)
