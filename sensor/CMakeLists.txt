# sensor: what the cameras deliver and how it is simulated. Two targets, so that a real camera's
# adapter takes the frame types without the simulator:
#   fruitcover::sensor   camera models (pinhole, 3×3 array), frame types, PNG image files
#   fruitcover::renderer the simulated RGB-D camera and camera array, rendered with Embree 3
fruitcover_add_library(sensor
  SOURCES src/camera.cpp src/image_io.cpp
  DEPS fruitcover::core opencv_core
  PRIVATE_DEPS opencv_imgcodecs)

add_library(fruitcover_renderer src/renderer.cpp)
set_source_files_properties(src/renderer.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
add_library(fruitcover::renderer ALIAS fruitcover_renderer)
target_include_directories(fruitcover_renderer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/renderer/include)
target_link_libraries(fruitcover_renderer PUBLIC fruitcover::sensor fruitcover::scene PRIVATE fruitcover_options embree TBB::tbb)
fruitcover_check_headers(renderer ${CMAKE_CURRENT_SOURCE_DIR}/renderer/include)

fruitcover_add_test(sensor_tests
  SOURCES test/camera_test.cpp test/renderer_test.cpp
  DEPS fruitcover::renderer opencv_imgproc opencv_imgcodecs)
