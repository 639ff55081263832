find_package(GTest REQUIRED)
include(GoogleTest)

# cpatch_add_gtest(<name> SOURCES <files...> [LIBS <targets...>] [USES_PCL] [LABELS <labels...>])
#   One executable per module family; tests are discovered so each TEST shows
#   up in ctest on its own.
function(cpatch_add_gtest name)
  cmake_parse_arguments(ARG "USES_PCL" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE cpatch::core ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE CPATCH_DATA_DIR="${CPATCH_DATA_DIR}"
                                             CPATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(ARG_USES_PCL)
    cpatch_configure_target(${name} USES_PCL)
  else()
    cpatch_configure_target(${name})
  endif()
  # A list inside PROPERTIES must keep its semicolons escaped.
  string(REPLACE ";" "\\;" labels "unit;${ARG_LABELS}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}")
endfunction()

# One folder per module; each owns its CMakeLists.txt.
foreach(module core sensor fit validate ceres cloud detect pcl sim robot refine tools package properties cli_reliability)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    add_subdirectory(${module})
  endif()
endforeach()
