# Google Benchmark binaries; figures and commands are recorded in docs/performance.md.
function(fruitcover_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fruitcover::renderer benchmark::benchmark TBB::tbb fruitcover_options)
  target_compile_definitions(${name} PRIVATE FRUITCOVER_SHARED_DIR="${FRUITCOVER_SHARED_DIR}")
endfunction()

fruitcover_add_bench(render_bench render_bench.cpp)

add_library(fruitcover_bench_frames STATIC bench_frames.cpp)
target_link_libraries(fruitcover_bench_frames PUBLIC fruitcover::renderer fruitcover::perception PRIVATE fruitcover_options)
target_compile_definitions(fruitcover_bench_frames PRIVATE FRUITCOVER_SHARED_DIR="${FRUITCOVER_SHARED_DIR}")

fruitcover_add_bench(map_bench map_bench.cpp)
target_link_libraries(map_bench PRIVATE fruitcover_bench_frames fruitcover::map fruitcover::perception)

fruitcover_add_bench(robot_bench robot_bench.cpp)
target_link_libraries(robot_bench PRIVATE fruitcover::robot fruitcover::perception)

fruitcover_add_bench(planning_bench planning_bench.cpp)
target_link_libraries(planning_bench PRIVATE fruitcover_bench_frames fruitcover::planning)

fruitcover_add_bench(environment_bench environment_bench.cpp)
target_link_libraries(environment_bench PRIVATE fruitcover::sim)

# Cost against row length on the generated glasshouse rows (issue 18); minutes per run.
fruitcover_add_bench(row_scaling_bench row_scaling_bench.cpp)
target_link_libraries(row_scaling_bench PRIVATE fruitcover::sim fruitcover::experiment)

# The row planner's stretch bookkeeping against row length (issue 36).
fruitcover_add_bench(row_stretches_bench row_stretches_bench.cpp)
target_link_libraries(row_stretches_bench PRIVATE fruitcover_bench_frames fruitcover::planning)
