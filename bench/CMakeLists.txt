# Google Benchmark binaries; figures and commands are recorded in docs/performance.md.
function(fruitcover_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fruitcover::sensor benchmark::benchmark fruitcover_options)
  target_compile_definitions(${name} PRIVATE FRUITCOVER_SHARED_DIR="${FRUITCOVER_SHARED_DIR}")
endfunction()

fruitcover_add_bench(render_bench render_bench.cpp)
