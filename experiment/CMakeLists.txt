# experiment: batches of trials as separate processes (jobs, shards, resume) and the report over
# them (curves, Table I with significance tests, results.json).
fruitcover_add_library(experiment
  SOURCES src/spec.cpp src/runner.cpp src/plot.cpp src/report.cpp src/report_document.cpp
  DEPS fruitcover::statistics fruitcover::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json PkgConfig::PLPLOT)

fruitcover_add_test(experiment_tests
  SOURCES test/spec_test.cpp test/report_test.cpp
  DEPS fruitcover::experiment nlohmann_json::nlohmann_json)
