# outputs: what a trial writes, declared once (metrics.csv's columns, units and descriptions) and
# read back by one reader; just above core, so that the report reads trials without the simulator.
fruitcover_add_library(outputs
  SOURCES src/metrics_table.cpp
  DEPS fruitcover::core)

fruitcover_add_test(outputs_tests
  SOURCES test/metrics_table_test.cpp
  DEPS fruitcover::outputs)
