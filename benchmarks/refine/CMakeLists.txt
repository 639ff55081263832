# Stage III (batch localization, 1 and 2 threads), each Stage IV step and the
# whole Stage III+IV on one simulated valve frame.
cpatch_add_benchmark(refine_benchmark SOURCES refine_benchmark.cpp)
target_include_directories(refine_benchmark PRIVATE "${PROJECT_SOURCE_DIR}/tests")
