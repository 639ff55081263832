#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer job (halts on the first error).
#
# 1. g++, Debug -O1 -g1, CPATCH_SANITIZE: every unit test the build has
#    (label unit: core, sensor, fit, validate, cloud, detect, pcl, sim, robot,
#    refine, viz, task, properties, the fuzz regression tests) and the fuzz
#    targets with the standalone driver (corpus replay + bounded mutations).
#    Only the test targets are built: the tool, Ceres, benchmarks and
#    examples are off (the option CPATCH_SANITIZE still builds them when they
#    are on). -g1 (line tables) keeps file:line in the reports and compiles
#    faster than -g.
# 2. clang++ with libFuzzer (when clang++ can link -fsanitize=fuzzer): the
#    same fuzz targets, coverage-guided, for a bounded time each
#    (CPATCH_FUZZ_SECONDS, default 20; .ci/run gives 10).
#    CPATCH_SANITIZE_LIBFUZZER=0 skips it.
#
# Both builds are unity builds (CMAKE_UNITY_BUILD): a target's sources are
# compiled as one translation unit, so the heavy headers (Eigen, the fitter,
# Method I, the pipeline) are parsed and instantiated once per test program
# instead of once per test file. That is what brings stage 1 from about an
# hour of compilation on two cores to about a quarter of one.
#
# Build trees: ./build-sanitize and ./build-fuzz (set CPATCH_SANITIZE_JOBS to
# change the parallelism, default nproc). Each stage prints how long its
# build and its tests took.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${CPATCH_SANITIZE_JOBS:-$(nproc)}"
fuzz_seconds="${CPATCH_FUZZ_SECONDS:-20}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:halt_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"

common=(-DCPATCH_SANITIZE=ON -DCPATCH_BUILD_TOOLS=OFF -DCPATCH_BUILD_EXAMPLES=OFF
        -DCPATCH_BUILD_BENCHMARKS=OFF -DCPATCH_BUILD_CERES=OFF -DCPATCH_BUILD_FUZZ=ON
        -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" -DCMAKE_UNITY_BUILD=ON)

fuzz_targets=(patch_decode_fuzz stage_spec_fuzz fit_fuzz organized_fuzz pcd_fuzz)

timed() {  # timed <what> <command...>: runs it, then prints its wall time
  local what="$1" start=$SECONDS
  shift
  "$@"
  echo "== sanitize: $what took $((SECONDS - start)) s"
}

configure() {  # configure <dir> <args...>: quiet unless it fails
  local dir="$1" generator=()
  shift
  # Ninja schedules the whole build at once: with a few large unity
  # translation units, make -j2 leaves a core idle for long stretches
  # (27 min against 16 for the same build). A tree configured before keeps
  # its generator.
  if [ ! -f "$dir/CMakeCache.txt" ] && command -v ninja > /dev/null; then generator=(-G Ninja); fi
  cmake -S . -B "$dir" "${generator[@]}" "$@" > "$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; exit 1; }
  rm -f "$dir.configure.log"
}

echo "== sanitize: g++ ASan+UBSan unit tests and fuzz replay (build-sanitize)"
configure build-sanitize "${common[@]}" -DCPATCH_BUILD_TESTS=ON
# Two rounds, the core first: when CI's time budget (.ci/run) stops this job,
# what it stopped in is the pipeline's higher layers, not the fitter, the
# parsers and the detectors, whose inputs come from outside.
core_targets=(core_test sensor_test fit_test validate_test properties_test cloud_test
              detect_test detect_mosd_test fuzz_regression_test pcd_regression_test "${fuzz_targets[@]}")
core_labels='^(core|sensor|fit|validate|properties|cloud|detect|fuzz)$'
timed "build of the core tests (build-sanitize)" cmake --build build-sanitize -j"$jobs" --target "${core_targets[@]}"
timed "core tests and fuzz replay (build-sanitize)" \
  ctest --test-dir build-sanitize --output-on-failure -j"$jobs" -L "$core_labels" -LE "fuzz-long|load"
timed "build of the other tests (build-sanitize)" cmake --build build-sanitize -j"$jobs"
timed "other unit tests (build-sanitize)" \
  ctest --test-dir build-sanitize --output-on-failure -j"$jobs" -L unit -LE "$core_labels|fuzz-long|load"

if [ "${CPATCH_SANITIZE_LIBFUZZER:-1}" = 0 ]; then
  echo "== sanitize: libFuzzer runs skipped (CPATCH_SANITIZE_LIBFUZZER=0)"
elif command -v clang++ > /dev/null &&
   echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' |
     clang++ -x c++ -fsanitize=fuzzer,address,undefined -o /dev/null - 2> /dev/null; then
  echo "== sanitize: clang++ libFuzzer targets, ${fuzz_seconds} s each (build-fuzz)"
  configure build-fuzz "${common[@]}" -DCPATCH_BUILD_TESTS=OFF -DCPATCH_BUILD_ROBOT=OFF \
    -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
    -DCPATCH_FUZZ_SECONDS="$fuzz_seconds"
  # Only the fuzz targets (and what they link): not the other libraries.
  timed "build (build-fuzz)" cmake --build build-fuzz -j"$jobs" --target "${fuzz_targets[@]}"
  timed "libFuzzer runs (build-fuzz)" ctest --test-dir build-fuzz --output-on-failure -j"$jobs" -L fuzz -LE fuzz-long
else
  echo "== sanitize: clang++ with -fsanitize=fuzzer not available; libFuzzer runs skipped"
fi
