# perception: red-fruit detection in images (OpenCV) and the map's input scans made from frames.
fruitcover_add_library(perception
  SOURCES src/roi_detector.cpp src/scan_builder.cpp src/fruit_segmentation.cpp
  DEPS fruitcover::sensor opencv_core
  PRIVATE_DEPS opencv_imgproc)

fruitcover_add_test(perception_tests
  SOURCES test/roi_detector_test.cpp test/scan_builder_test.cpp test/detection_quality_test.cpp test/fruit_segmentation_test.cpp
  DEPS fruitcover::perception fruitcover::renderer opencv_imgproc)
