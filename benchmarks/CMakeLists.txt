# C++ micro-benchmarks (Google Benchmark), built with -DSEGSTEREO_BUILD_BENCHMARKS=ON.
# Whole-pipeline benchmarks are the Python scripts beside this file
# (run_all.py writes docs/BENCHMARKS.md); benchmarks/README.md says how to run both.
find_package(benchmark REQUIRED)

# segstereo_add_benchmark(<name> <source>...): one executable per stage,
# linked with the library and Google Benchmark's main. Stage owners add theirs
# with one line below.
function(segstereo_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE segstereo::segstereo benchmark::benchmark benchmark::benchmark_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${SEGSTEREO_WARNINGS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/benchmarks)
endfunction()

segstereo_add_benchmark(bench_evaluate bench_evaluate.cpp)
segstereo_add_benchmark(bench_sgbm bench_sgbm.cpp)
