# C++ micro-benchmarks (Google Benchmark). Whole-pipeline benchmarks are the
# Python scripts beside this file; see docs/BENCHMARKS.md.
find_package(benchmark REQUIRED)
