# eval: fruit coverage metrics (the paper's and ours) and the statistics of reports over trials.
fruitcover_add_library(eval
  SOURCES src/metrics.cpp src/statistics.cpp
  DEPS fruitcover::map fruitcover::scene)

fruitcover_add_test(eval_tests
  SOURCES test/metrics_test.cpp test/statistics_test.cpp
  DEPS fruitcover::eval)
