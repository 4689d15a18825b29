# map: the ROI octree on OctoMap, fast frame insertion, frontiers, proximity field, clusters (no
# fruit: the instances are fruits/).
find_package(octomap REQUIRED)
fruitcover_add_library(map
  SOURCES src/roi_octree.cpp src/node_pool.cpp src/known_space.cpp src/frame_inserter.cpp src/roi_map.cpp
  DEPS fruitcover::core ${OCTOMAP_LIBRARIES}
  PRIVATE_DEPS TBB::tbb)
target_include_directories(fruitcover_map SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
set_source_files_properties(src/frame_inserter.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

fruitcover_add_test(map_tests
  SOURCES test/roi_octree_test.cpp test/frame_inserter_test.cpp test/ray_walk_test.cpp test/roi_map_test.cpp
  DEPS fruitcover::map fruitcover::perception fruitcover::renderer TBB::tbb)
