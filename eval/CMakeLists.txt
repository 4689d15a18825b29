# eval: fruit coverage metrics of a map against the scene's ground truth (the paper's, by the
# authors' evaluator, and ours; the statistics over trials are statistics/).
fruitcover_add_library(eval
  SOURCES src/metrics.cpp
  DEPS fruitcover::fruits fruitcover::map fruitcover::scene fruitcover::outputs
  PRIVATE_DEPS TBB::tbb)

fruitcover_add_test(eval_tests
  SOURCES test/metrics_test.cpp
  DEPS fruitcover::eval)
