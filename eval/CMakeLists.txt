# eval: how good a map is. Two targets:
#   fruitcover::eval        fruit coverage metrics of a map against the scene's ground truth
#   fruitcover::statistics  dependency-free statistics of reports over trials (summaries, curves
#                           on a grid, Mann–Whitney U), which the report uses without any map
add_library(fruitcover_statistics src/statistics.cpp)
add_library(fruitcover::statistics ALIAS fruitcover_statistics)
target_include_directories(fruitcover_statistics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/statistics/include)
target_link_libraries(fruitcover_statistics PRIVATE fruitcover_options)
fruitcover_check_headers(statistics ${CMAKE_CURRENT_SOURCE_DIR}/statistics/include)

fruitcover_add_library(eval
  SOURCES src/metrics.cpp
  DEPS fruitcover::map fruitcover::scene fruitcover::outputs)

fruitcover_add_test(eval_tests
  SOURCES test/metrics_test.cpp test/statistics_test.cpp
  DEPS fruitcover::eval fruitcover::statistics)
