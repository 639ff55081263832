# Fuzz targets: each <name>_fuzz.cpp defines LLVMFuzzerTestOneInput.
#
# Engine: with clang (and CPATCH_FUZZ_ENGINE=libfuzzer, the default there)
# the targets link libFuzzer (-fsanitize=fuzzer) and run coverage-guided for
# CPATCH_FUZZ_SECONDS each; with any other compiler they link the standalone
# driver (driver/standalone_driver.cpp), which replays the seed corpus and
# then CPATCH_FUZZ_RUNS deterministic mutations of it. Either way they run as
# ctest tests with the label `fuzz` (bounded, part of the default run) and
# `fuzz-long` (CPATCH_FUZZ_LONG_SECONDS each; excluded from the default run).
#
# Seed corpora: corpus/<name>/ (regenerate with corpus/make_corpus.py).
# Crash reproducers are kept in corpus/<name>/ too, so every run replays them.

set(CPATCH_FUZZ_SECONDS 20 CACHE STRING "Seconds per fuzz target in the `fuzz` ctest label")
set(CPATCH_FUZZ_LONG_SECONDS 600 CACHE STRING "Seconds per fuzz target in the `fuzz-long` ctest label")
set(CPATCH_FUZZ_RUNS 4000 CACHE STRING "Mutations per target of the standalone driver in the `fuzz` label")
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(default_engine libfuzzer)
else()
  set(default_engine standalone)
endif()
set(CPATCH_FUZZ_ENGINE ${default_engine} CACHE STRING "libfuzzer (clang only) or standalone")
set_property(CACHE CPATCH_FUZZ_ENGINE PROPERTY STRINGS libfuzzer standalone)

if(CPATCH_FUZZ_ENGINE STREQUAL "libfuzzer")
  add_library(cpatch_fuzz_engine INTERFACE)
  target_compile_options(cpatch_fuzz_engine INTERFACE -fsanitize=fuzzer)
  target_link_options(cpatch_fuzz_engine INTERFACE -fsanitize=fuzzer)
else()
  add_library(cpatch_fuzz_engine STATIC driver/standalone_driver.cpp)
  cpatch_configure_target(cpatch_fuzz_engine)
endif()

set(fuzz_work "${CMAKE_CURRENT_BINARY_DIR}/work")

# cpatch_add_fuzzer(<name> SOURCES <files...> [LIBS <targets...>] [USES_PCL])
function(cpatch_add_fuzzer name)
  cmake_parse_arguments(ARG "USES_PCL" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE cpatch::core ${ARG_LIBS} cpatch_fuzz_engine)
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  if(ARG_USES_PCL)
    cpatch_configure_target(${name} USES_PCL)
  else()
    cpatch_configure_target(${name})
  endif()
  set(corpus "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")
  set(work "${fuzz_work}/${name}")
  file(MAKE_DIRECTORY "${work}")
  if(CPATCH_FUZZ_ENGINE STREQUAL "libfuzzer")
    # New inputs go to the first directory (the build tree), never the sources.
    set(short -max_total_time=${CPATCH_FUZZ_SECONDS} -seed=1 -print_final_stats=1 "${work}" "${corpus}")
    set(long -max_total_time=${CPATCH_FUZZ_LONG_SECONDS} -print_final_stats=1 "${work}" "${corpus}")
  else()
    set(short -runs=${CPATCH_FUZZ_RUNS} -max_total_time=${CPATCH_FUZZ_SECONDS} "${corpus}")
    set(long -runs=100000000 -max_total_time=${CPATCH_FUZZ_LONG_SECONDS} -seed=0 "${corpus}")
  endif()
  add_test(NAME fuzz.${name} COMMAND ${name} ${short} WORKING_DIRECTORY "${work}")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS "fuzz" TIMEOUT 300)
  add_test(NAME fuzz_long.${name} COMMAND ${name} ${long} WORKING_DIRECTORY "${work}")
  math(EXPR long_timeout "${CPATCH_FUZZ_LONG_SECONDS} + 120")
  set_tests_properties(fuzz_long.${name} PROPERTIES LABELS "fuzz-long" TIMEOUT ${long_timeout})
endfunction()

cpatch_add_fuzzer(patch_decode_fuzz SOURCES patch_decode_fuzz.cpp)
cpatch_add_fuzzer(stage_spec_fuzz SOURCES stage_spec_fuzz.cpp)
cpatch_add_fuzzer(fit_fuzz SOURCES fit_fuzz.cpp)
cpatch_add_fuzzer(organized_fuzz SOURCES organized_fuzz.cpp)
if(TARGET cpatch::pcl)
  cpatch_add_fuzzer(pcd_fuzz SOURCES pcd_fuzz.cpp LIBS cpatch::pcl)
endif()

# The fuzzers' findings as unit tests (label unit: part of every test run).
if(COMMAND cpatch_add_gtest)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  cpatch_add_gtest(fuzz_regression_test SOURCES regression/fuzz_regression_test.cpp LABELS fuzz-regression)
  if(TARGET cpatch::pcl)
    cpatch_add_gtest(pcd_regression_test SOURCES regression/pcd_regression_test.cpp LIBS cpatch::pcl
                     LABELS fuzz-regression)
  endif()
endif()

