if(TARGET cpatch::viz)
  cpatch_add_benchmark(viz_benchmark SOURCES viz_benchmark.cpp LIBS cpatch::viz)
endif()
