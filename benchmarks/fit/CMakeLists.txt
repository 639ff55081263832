# BM_Fit and its peers (Ceres Problem, Ceres TinySolver, PCL MLS) in one
# binary so that ratios come from one run. The peers need Ceres / PCL and
# are compiled in their own translation units.
set(fit_benchmark_sources fit_benchmark.cpp)
set(fit_benchmark_libs "")
if(TARGET cpatch::ceres AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/fit_peers_ceres.cpp")
  list(APPEND fit_benchmark_sources fit_peers_ceres.cpp)
  list(APPEND fit_benchmark_libs cpatch::ceres)
endif()
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/fit_validate_benchmark.cpp")
  list(APPEND fit_benchmark_sources fit_validate_benchmark.cpp)
endif()
cpatch_add_benchmark(fit_benchmark SOURCES ${fit_benchmark_sources} LIBS ${fit_benchmark_libs})
target_include_directories(fit_benchmark PRIVATE "${PROJECT_SOURCE_DIR}/tests")
if(TARGET cpatch::pcl AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/fit_peers_pcl.cpp")
  # PCL's MLS peer: its own object library built with the distribution's flags.
  find_package(PCL 1.10 REQUIRED COMPONENTS common surface)
  add_library(fit_peers_pcl OBJECT fit_peers_pcl.cpp)
  target_include_directories(fit_peers_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_include_directories(fit_peers_pcl PRIVATE "${PROJECT_SOURCE_DIR}/tests")
  # PCL's usage requirements (definitions, include paths) on the object itself.
  target_link_libraries(fit_peers_pcl PRIVATE cpatch::core benchmark::benchmark ${PCL_LIBRARIES})
  target_compile_definitions(fit_peers_pcl PRIVATE ${PCL_DEFINITIONS})
  cpatch_configure_target(fit_peers_pcl USES_PCL)
  target_link_libraries(fit_benchmark PRIVATE fit_peers_pcl ${PCL_LIBRARIES})
endif()
