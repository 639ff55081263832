cmake_minimum_required(VERSION 3.16)
# C is enabled because PCL 1.13's config pulls in VTK, whose MPI lookup needs it.
project(cpatch VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Bounded curved patches and grasp affordances from range-sensor frames")

set(CPATCH_TOP_LEVEL OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(CPATCH_TOP_LEVEL ON)
endif()

option(CPATCH_BUILD_PCL "Build cpatch::pcl (PCD I/O, PCL adapters)" ON)
option(CPATCH_BUILD_CERES "Build cpatch::ceres (Ceres residuals and solver backend)" ON)
option(CPATCH_BUILD_ROBOT "Build cpatch::robot (URDF loading through urdfdom)" ON)
option(CPATCH_BUILD_VIZ "Build cpatch::viz (PNG and PLY writers through libpng)" ON)
option(CPATCH_BUILD_TOOLS "Build the cpatch command-line tool" ${CPATCH_TOP_LEVEL})
option(CPATCH_BUILD_EXAMPLES "Build the example programs" ${CPATCH_TOP_LEVEL})
option(CPATCH_BUILD_TESTS "Build the unit tests" ${CPATCH_TOP_LEVEL})
option(CPATCH_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${CPATCH_TOP_LEVEL})
option(CPATCH_NATIVE "Compile tests/benchmarks/tools that do not touch PCL with -march=native (never exported)" OFF)
option(CPATCH_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer (halts on UB)" OFF)
option(CPATCH_BUILD_FUZZ "Build the fuzz targets (libFuzzer under clang, a standalone replay driver otherwise)" ${CPATCH_TOP_LEVEL})
set(CPATCH_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Directory with the real Kinect frames (mosd/learn*.pcd); tests that need it skip when absent")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(CpatchCompileOptions)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# refine/batch_localization.hpp runs std::threads: consumers need the thread library.
find_package(Threads REQUIRED)

# ---- cpatch::core: header-only, Eigen only ---------------------------------
add_library(cpatch_core INTERFACE)
add_library(cpatch::core ALIAS cpatch_core)
set_target_properties(cpatch_core PROPERTIES EXPORT_NAME core)
target_include_directories(cpatch_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(cpatch_core INTERFACE cxx_std_17)
target_link_libraries(cpatch_core INTERFACE Eigen3::Eigen Threads::Threads)

set(CPATCH_EXPORTED_COMPONENTS core)
add_subdirectory(src)

if(CPATCH_BUILD_TOOLS)
  add_subdirectory(src/tools)
endif()
if(CPATCH_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(CPATCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CPATCH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(CPATCH_BUILD_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

include(CpatchInstall)
