# renderer: the simulated RGB-D camera and camera array, ray cast with Embree 3 in the scene's
# meshes (types in namespace fruitcover::sensor: they are the sensors, simulated).
fruitcover_add_library(renderer
  SOURCES src/renderer.cpp
  DEPS fruitcover::sensor fruitcover::scene
  PRIVATE_DEPS embree TBB::tbb)
set_source_files_properties(src/renderer.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

fruitcover_add_test(renderer_tests
  SOURCES test/renderer_test.cpp
  DEPS fruitcover::renderer opencv_imgproc opencv_imgcodecs)
