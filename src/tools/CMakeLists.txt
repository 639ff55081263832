# The `cpatch` tool. Each subcommand is one command_<name>.cpp that registers
# itself (see command_registry.hpp); cli_*.cpp hold shared helpers.
find_package(nlohmann_json 3 REQUIRED)
file(GLOB tool_sources CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/command_*.cpp" "${CMAKE_CURRENT_SOURCE_DIR}/cli_*.cpp")
add_executable(cpatch_tool main.cpp ${tool_sources})
set_target_properties(cpatch_tool PROPERTIES OUTPUT_NAME cpatch RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
target_include_directories(cpatch_tool PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(cpatch_tool PRIVATE cpatch::core cpatch::pcl cpatch::task cpatch::viz nlohmann_json::nlohmann_json)
foreach(optional cpatch::robot cpatch::detect_pcl)
  if(TARGET ${optional})
    target_link_libraries(cpatch_tool PRIVATE ${optional})
  endif()
endforeach()
if(TARGET cpatch::robot)
  target_compile_definitions(cpatch_tool PRIVATE CPATCH_TOOL_HAS_URDF=1)  # --robot FILE.urdf
endif()
# The tool itself includes no PCL header (cpatch::pcl hides them), so it may use
# the native flags when asked.
cpatch_configure_target(cpatch_tool)
install(TARGETS cpatch_tool RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
