# cpatch::viz: PNG and PLY writers (libpng, private). The drawing headers
# under include/cpatch/viz/ are header-only; this target adds write_png and
# write_ply.
if(NOT CPATCH_BUILD_VIZ)
  return()
endif()
find_package(PNG REQUIRED)

add_library(cpatch_viz STATIC png.cpp ply.cpp)
add_library(cpatch::viz ALIAS cpatch_viz)
set_target_properties(cpatch_viz PROPERTIES EXPORT_NAME viz POSITION_INDEPENDENT_CODE ON)
target_link_libraries(cpatch_viz PUBLIC cpatch::core PRIVATE PNG::PNG)
cpatch_configure_target(cpatch_viz)

list(APPEND CPATCH_EXPORTED_COMPONENTS viz)
set(CPATCH_EXPORTED_COMPONENTS ${CPATCH_EXPORTED_COMPONENTS} PARENT_SCOPE)
