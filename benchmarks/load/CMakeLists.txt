# Load test: a million patch fits across threads with bounded memory (not a
# Google Benchmark: one long run that reports throughput and peak RSS).
#   ./benchmarks/load/cpatch_load_fit [--patches N] [--threads T]
add_executable(cpatch_load_fit load_fit.cpp)
target_link_libraries(cpatch_load_fit PRIVATE cpatch::core)
target_include_directories(cpatch_load_fit PRIVATE "${PROJECT_SOURCE_DIR}/tests")
cpatch_configure_target(cpatch_load_fit)
if(CPATCH_BUILD_TESTS)
  # A short run in the default test set (label load): the program fails when
  # memory grows with the patch count.
  add_test(NAME load.fit_smoke COMMAND cpatch_load_fit --patches 20000 --batch 1024 --threads 2)
  set_tests_properties(load.fit_smoke PROPERTIES LABELS "load" TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "memory bounded")
endif()
