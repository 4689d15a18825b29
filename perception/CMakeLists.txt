# perception: red-fruit detection in images (OpenCV) and ROI-labelled point clouds for the map.
fruitcover_add_library(perception
  SOURCES src/roi_detector.cpp src/labelled_cloud.cpp
  DEPS fruitcover::sensor opencv_core
  PRIVATE_DEPS opencv_imgproc)

fruitcover_add_test(perception_tests
  SOURCES test/roi_detector_test.cpp test/labelled_cloud_test.cpp
  DEPS fruitcover::perception opencv_imgproc)
