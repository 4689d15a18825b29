# fruits: the fruit instances a ROI map holds (association of each frame's fruit segments, merges
# and splits, a superellipsoid fit per fruit) and FruitMap, the map and its instances fed together.
# Between map (which knows no fruit) and planning, eval, sim.
fruitcover_add_library(fruits
  SOURCES src/fruit_instances.cpp src/shape_fit.cpp src/fruit_map.cpp
  DEPS fruitcover::map fruitcover::core
  PRIVATE_DEPS TBB::tbb)

fruitcover_add_test(fruits_tests
  SOURCES test/fruit_instances_test.cpp
  DEPS fruitcover::fruits fruitcover::perception fruitcover::renderer TBB::tbb)
