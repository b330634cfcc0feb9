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

# Segmenter: time per pixel (Google Benchmark) and a streaming peak-memory tool.
add_executable(bench_segmenter bench_segmenter.cpp)
target_link_libraries(bench_segmenter PRIVATE segstereo::segstereo benchmark::benchmark ${OpenCV_LIBS})
target_include_directories(bench_segmenter SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(bench_segmenter PRIVATE ${SEGSTEREO_WARNINGS})
add_executable(segmenter_stream segmenter_stream.cpp)
target_link_libraries(segmenter_stream PRIVATE segstereo::segstereo ${OpenCV_LIBS})
target_include_directories(segmenter_stream SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(segmenter_stream PRIVATE ${SEGSTEREO_WARNINGS})
segstereo_add_benchmark(bench_matcher bench_matcher.cpp)
