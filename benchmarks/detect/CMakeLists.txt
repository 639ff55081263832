# Detection stages; reads the mOSD frames through cpatch::pcl (no PCL header here).
if(TARGET cpatch::pcl)
  cpatch_add_benchmark(detect_benchmark SOURCES detect_benchmark.cpp LIBS cpatch::pcl)
  target_include_directories(detect_benchmark PRIVATE "${PROJECT_SOURCE_DIR}/tests")
endif()
