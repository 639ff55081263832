# One executable per example file; each is a small, complete program a user
# can copy. Examples that read PCD files link cpatch::pcl.
file(GLOB example_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(source ${example_sources})
  get_filename_component(name "${source}" NAME_WE)
  add_executable(example_${name} "${source}")
  set_target_properties(example_${name} PROPERTIES OUTPUT_NAME ${name})
  target_link_libraries(example_${name} PRIVATE cpatch::core)
  if(TARGET cpatch::pcl)
    target_link_libraries(example_${name} PRIVATE cpatch::pcl)
  endif()
  cpatch_configure_target(example_${name})
endforeach()
