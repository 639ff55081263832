cpatch_add_benchmark(fit_benchmark SOURCES fit_benchmark.cpp)
target_include_directories(fit_benchmark PRIVATE "${PROJECT_SOURCE_DIR}/tests")
