# A minimal downstream project: what a user writes to use an installed cpatch.
cmake_minimum_required(VERSION 3.16)
project(cpatch_consumer LANGUAGES C CXX)
find_package(cpatch 0.1 REQUIRED COMPONENTS pcl)
add_executable(cpatch_consumer main.cpp)
target_link_libraries(cpatch_consumer PRIVATE cpatch::core cpatch::pcl)
