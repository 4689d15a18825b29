# core: geometry value types, configuration reading, errors, randomness, atomic file output.
set(version_source ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(fruitcover_version_source
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${version_source} -DVERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/WriteVersion.cmake
  BYPRODUCTS ${version_source}
  COMMENT "Recording the git commit")
fruitcover_add_library(core
  SOURCES src/geometry.cpp src/rng.cpp src/atomic_file.cpp src/yaml_fields.cpp src/text.cpp src/csv_table.cpp src/output_columns.cpp src/config.cpp ${version_source}
  DEPS Eigen3::Eigen yaml-cpp fmt::fmt spdlog::spdlog)
add_dependencies(fruitcover_core fruitcover_version_source)

fruitcover_add_test(core_tests
  SOURCES test/geometry_test.cpp test/rng_test.cpp test/yaml_fields_test.cpp test/config_test.cpp test/atomic_file_test.cpp test/text_test.cpp test/csv_table_test.cpp
  DEPS fruitcover::core)
