# sensor: the simulated RGB-D camera and 3×3 camera array, rendered with Embree 3.
fruitcover_add_library(sensor
  SOURCES src/camera.cpp src/renderer.cpp src/image_io.cpp
  DEPS fruitcover::scene opencv_core
  PRIVATE_DEPS embree TBB::tbb opencv_imgcodecs)

fruitcover_add_test(sensor_tests
  SOURCES test/camera_test.cpp test/renderer_test.cpp
  DEPS fruitcover::sensor opencv_imgproc opencv_imgcodecs)
