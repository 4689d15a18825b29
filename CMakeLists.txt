cmake_minimum_required(VERSION 3.22)
project(fruitcover VERSION 0.1.0 LANGUAGES CXX)

# fruitcover: viewpoint planning for fruit coverage (see README.md and docs/architecture.md).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# fruitcover's libraries are static. Defined before any find_package: catkin's CMake modules (ROS)
# define BUILD_SHARED_LIBS as ON when nobody has, which would turn every library shared.
option(BUILD_SHARED_LIBS "Build fruitcover's libraries as shared libraries" OFF)
# Position-independent code: the static libraries also go into the Python extension module.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
option(FRUITCOVER_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(FRUITCOVER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FRUITCOVER_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FRUITCOVER_BUILD_BENCH "Build the Google Benchmark binaries under bench/" ON)
option(FRUITCOVER_FUZZ "Build the libFuzzer targets too (clang only; libraries get -fsanitize=fuzzer-no-link)" OFF)
option(FRUITCOVER_CHECK_LAYERS "Compile every public header alone and test each layer's link closure" ON)
option(FRUITCOVER_UNITY_BUILD "Compile each target's sources in unity batches (a third of the build time)" ON)
# Most of a file's compile time here goes to the same heavy headers (Eigen, OctoMap, OMPL, CLI11,
# spdlog) in every file; batches of 8 compile them once per batch. Files whose anonymous-namespace
# types are members of a class (GCC's -Wsubobject-linkage in a unity file) opt out one by one.
if(FRUITCOVER_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()
option(FRUITCOVER_CCACHE "Compile through ccache when it is installed (scripts/setup.sh installs it where apt can)" ON)
# ccache pays off when a folder is built again (a developer's next scripts/test.sh, a CI whose cache
# persists): unchanged unity batches come from the cache. A fresh machine's first build gains
# nothing from it and loses little (docs/performance.md, "Build and CI time").
if(FRUITCOVER_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(FRUITCOVER_CCACHE_PROGRAM ccache)
  if(FRUITCOVER_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${FRUITCOVER_CCACHE_PROGRAM}")
  endif()
endif()

# The paper authors' assets live beside the project checkout, never inside it.
set(FRUITCOVER_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH
    "Folder holding the shared test data (gazebo/, REFERENCE.md)")

include(cmake/FruitcoverHelpers.cmake)
include(cmake/Dependencies.cmake)

if(FRUITCOVER_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

# One folder per stage of the data's way; lower layers never include higher ones.
add_subdirectory(core)
add_subdirectory(outputs)
add_subdirectory(scene)
add_subdirectory(sensor)
add_subdirectory(renderer)
add_subdirectory(perception)
add_subdirectory(map)
add_subdirectory(fruits)
add_subdirectory(robot)
add_subdirectory(planning)
add_subdirectory(statistics)
add_subdirectory(eval)
add_subdirectory(session)
add_subdirectory(sim)
add_subdirectory(experiment)
# ros before cli: `fruitcover map --bag` links the ROS side's rosbag reader when it is built.
add_subdirectory(ros)
add_subdirectory(cli)
add_subdirectory(python)
if(FRUITCOVER_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(fuzz)

# The layering rules (cmake/LayerRules.cmake) checked against what each library really links.
if(FRUITCOVER_CHECK_LAYERS AND FRUITCOVER_BUILD_TESTS)
  include(cmake/LayerRules.cmake)
  fruitcover_write_link_closures(${FRUITCOVER_LAYERS})
  add_test(NAME layering COMMAND ${CMAKE_COMMAND} -DLAYERS=${PROJECT_BINARY_DIR}/layers.txt
                                 -DRULES=${PROJECT_SOURCE_DIR}/cmake/LayerRules.cmake -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
  # The check itself must catch a violation: a made-up closure where map links the renderer.
  add_test(NAME layering_catches_violations COMMAND ${CMAKE_COMMAND} -DLAYERS=${PROJECT_SOURCE_DIR}/cmake/test/bad_layers.txt
                                 -DRULES=${PROJECT_SOURCE_DIR}/cmake/LayerRules.cmake -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
  set_tests_properties(layering_catches_violations PROPERTIES PASS_REGULAR_EXPRESSION
                       "map links embree, which it must not.*map links the renderer layer")
endif()
