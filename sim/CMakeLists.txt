# sim: the simulator's implementations of the planning interfaces (robot, cameras) and trials.
fruitcover_add_library(sim
  SOURCES src/simulated_robot.cpp src/trial.cpp src/config_aliases.cpp src/overview.cpp src/environment.cpp src/viewer.cpp
  DEPS fruitcover::session fruitcover::planning fruitcover::robot fruitcover::renderer fruitcover::perception fruitcover::eval
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_imgproc opencv_imgcodecs)

fruitcover_add_test(sim_tests
  SOURCES test/simulated_robot_test.cpp test/overview_test.cpp test/trial_config_test.cpp test/trial_outputs_test.cpp test/environment_test.cpp
  DEPS fruitcover::sim fruitcover::perception fruitcover::scene nlohmann_json::nlohmann_json)

# The trial viewer in a real browser: Debian's chromium, headless with SwiftShader WebGL (runs once).
find_program(FRUITCOVER_CHROMIUM chromium)
if(FRUITCOVER_CHROMIUM AND TARGET fruitcover_sim)
  add_test(NAME viewer_browser
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/viewer_browser_test.py
                   --cli $<TARGET_FILE:fruitcover> --out ${PROJECT_BINARY_DIR}/artifacts/viewer)
  set_tests_properties(viewer_browser PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS "browser;e2e")
elseif(DEFINED ENV{CI})
  message(FATAL_ERROR "CI: chromium is missing for the viewer's browser test (scripts/setup.sh installs it)")
endif()
