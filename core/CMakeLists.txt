# core: geometry value types, configuration reading, errors, randomness, atomic file output.
fruitcover_add_library(core
  SOURCES src/geometry.cpp src/rng.cpp src/atomic_file.cpp src/yaml_fields.cpp src/text.cpp
  DEPS Eigen3::Eigen yaml-cpp fmt::fmt spdlog::spdlog)

fruitcover_add_test(core_tests
  SOURCES test/geometry_test.cpp test/rng_test.cpp test/yaml_fields_test.cpp test/atomic_file_test.cpp test/text_test.cpp
  DEPS fruitcover::core)
