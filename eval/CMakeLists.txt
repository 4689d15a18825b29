# eval: fruit coverage metrics (the paper's and ours); statistics for reports follow.
fruitcover_add_library(eval
  SOURCES src/metrics.cpp
  DEPS fruitcover::map fruitcover::scene)

fruitcover_add_test(eval_tests
  SOURCES test/metrics_test.cpp
  DEPS fruitcover::eval)
