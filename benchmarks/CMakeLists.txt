# C++ micro-benchmarks (Google Benchmark). Whole-pipeline benchmarks are the
# Python scripts beside this file; see docs/BENCHMARKS.md.
find_package(benchmark REQUIRED)

# Segmenter: time per pixel (Google Benchmark) and a streaming peak-memory tool.
add_executable(bench_segmenter bench_segmenter.cpp)
target_link_libraries(bench_segmenter PRIVATE segstereo::segstereo benchmark::benchmark ${OpenCV_LIBS})
target_include_directories(bench_segmenter SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(bench_segmenter PRIVATE ${SEGSTEREO_WARNINGS})
add_executable(segmenter_stream segmenter_stream.cpp)
target_link_libraries(segmenter_stream PRIVATE segstereo::segstereo ${OpenCV_LIBS})
target_include_directories(segmenter_stream SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(segmenter_stream PRIVATE ${SEGSTEREO_WARNINGS})
