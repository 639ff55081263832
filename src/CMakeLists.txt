# Compiled components. Each lives in its own folder and target so that the
# header-only core never drags PCL, Ceres or urdfdom into a consumer's build.
foreach(component pcl ceres robot detect_pcl viz task)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${component}/CMakeLists.txt")
    add_subdirectory(${component})
  endif()
endforeach()
set(CPATCH_EXPORTED_COMPONENTS ${CPATCH_EXPORTED_COMPONENTS} PARENT_SCOPE)
