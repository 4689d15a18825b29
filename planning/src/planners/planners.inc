// The registered planners, in report order: one line per planner, naming the function in
// planning/src/planners/<name>.cpp that describes it (see planner_registry.hpp).
FRUITCOVER_PLANNER(combinedPlanner)
FRUITCOVER_PLANNER(combinedPaperPlanner)
FRUITCOVER_PLANNER(globalPlanner)
FRUITCOVER_PLANNER(randomPlanner)
FRUITCOVER_PLANNER(moveToSeePlanner)
FRUITCOVER_PLANNER(sweepPlanner)
FRUITCOVER_PLANNER(rowPlanner)
FRUITCOVER_PLANNER(vmpPlanner)
