if(NOT CPATCH_BUILD_PCL)
  return()
endif()
find_package(PCL 1.10 REQUIRED COMPONENTS common io)

# cpatch::pcl: PCD I/O and adapters between PCL clouds and cpatch types. Its
# public headers include no PCL header except those under cpatch/pcl/adapters/.
add_library(cpatch_pcl STATIC pcd_io.cpp label_pcd.cpp)
add_library(cpatch::pcl ALIAS cpatch_pcl)
set_target_properties(cpatch_pcl PROPERTIES EXPORT_NAME pcl POSITION_INDEPENDENT_CODE ON)
target_link_libraries(cpatch_pcl PUBLIC cpatch::core PRIVATE ${PCL_LIBRARIES})
target_include_directories(cpatch_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(cpatch_pcl PRIVATE ${PCL_DEFINITIONS})
cpatch_configure_target(cpatch_pcl USES_PCL)

list(APPEND CPATCH_EXPORTED_COMPONENTS pcl)
set(CPATCH_EXPORTED_COMPONENTS ${CPATCH_EXPORTED_COMPONENTS} PARENT_SCOPE)
