# The neighbourhood benchmark runs PCL's OrganizedNeighbor and k-d tree as
# peers in the same binary, so it is a PCL translation unit (no -march=native).
find_package(PCL 1.10 REQUIRED COMPONENTS common search kdtree)
cpatch_add_benchmark(cloud_benchmark SOURCES cloud_benchmark.cpp LIBS ${PCL_LIBRARIES} USES_PCL)
target_include_directories(cloud_benchmark SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_include_directories(cloud_benchmark PRIVATE "${PROJECT_SOURCE_DIR}/tests")
target_compile_definitions(cloud_benchmark PRIVATE ${PCL_DEFINITIONS})
