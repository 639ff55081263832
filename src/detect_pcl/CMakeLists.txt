if(NOT CPATCH_BUILD_PCL)
  return()
endif()
find_package(PCL 1.10 REQUIRED COMPONENTS common kdtree search features filters registration)

# cpatch::detect_pcl: Method II (template matching with FPFH + SAC-IA). Its
# public header (cpatch/detect/template_matching.hpp) includes no PCL header.
add_library(cpatch_detect_pcl STATIC template_matching.cpp)
add_library(cpatch::detect_pcl ALIAS cpatch_detect_pcl)
set_target_properties(cpatch_detect_pcl PROPERTIES EXPORT_NAME detect_pcl POSITION_INDEPENDENT_CODE ON)
target_link_libraries(cpatch_detect_pcl PUBLIC cpatch::core PRIVATE ${PCL_LIBRARIES})
target_include_directories(cpatch_detect_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_include_directories(cpatch_detect_pcl PRIVATE "${PROJECT_SOURCE_DIR}/src")
target_compile_definitions(cpatch_detect_pcl PRIVATE ${PCL_DEFINITIONS})
cpatch_configure_target(cpatch_detect_pcl USES_PCL)
# GCC 12 reports -Warray-bounds false positives inside Eigen's Umeyama and
# PCL's SVD estimation instantiated here; nothing in this file indexes arrays.
target_compile_options(cpatch_detect_pcl PRIVATE -Wno-array-bounds)

list(APPEND CPATCH_EXPORTED_COMPONENTS detect_pcl)
set(CPATCH_EXPORTED_COMPONENTS ${CPATCH_EXPORTED_COMPONENTS} PARENT_SCOPE)
