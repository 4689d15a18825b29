# statistics: dependency-free statistics of reports over trials (summaries, curves on a grid,
# Mann–Whitney U), which the report uses without any map (namespace fruitcover::eval).
fruitcover_add_library(statistics
  SOURCES src/statistics.cpp)

fruitcover_add_test(statistics_tests
  SOURCES test/statistics_test.cpp
  DEPS fruitcover::statistics)
