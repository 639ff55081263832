# Kinematics benchmarks; KDL (Debian liborocos-kdl-dev) runs as a peer in the
# same binary when it is installed.
find_package(orocos_kdl QUIET)
cpatch_add_benchmark(robot_benchmark SOURCES robot_benchmark.cpp)
if(orocos_kdl_FOUND)
  target_link_libraries(robot_benchmark PRIVATE ${orocos_kdl_LIBRARIES})
  target_include_directories(robot_benchmark SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  target_compile_definitions(robot_benchmark PRIVATE CPATCH_HAVE_KDL=1)
endif()
