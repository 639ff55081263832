find_package(GTest REQUIRED)
include(GoogleTest)

# cpatch_add_gtest(<name> SOURCES <files...> [LIBS <targets...>] [USES_PCL] [LABELS <labels...>])
#   One executable per module family; tests are discovered so each TEST shows
#   up in ctest on its own.
function(cpatch_add_gtest name)
  cmake_parse_arguments(ARG "USES_PCL" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE cpatch::core ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests")  # support/ helpers
  target_compile_definitions(${name} PRIVATE CPATCH_DATA_DIR="${CPATCH_DATA_DIR}"
                                             CPATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(ARG_USES_PCL)
    cpatch_configure_target(${name} USES_PCL)
  else()
    cpatch_configure_target(${name})
  endif()
  # Labels: unit, the module folder's name and any given. gtest_discover_tests
  # flattens a list passed through PROPERTIES, so the labels are set by a
  # script ctest includes after the discovered tests (it lists them in
  # <name>_TESTS).
  get_filename_component(module "${CMAKE_CURRENT_SOURCE_DIR}" NAME)
  set(labels unit ${module} ${ARG_LABELS})
  list(REMOVE_DUPLICATES labels)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  set(label_script "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
  file(WRITE "${label_script}" "foreach(test IN LISTS ${name}_TESTS)\n"
                               "  set_tests_properties(\"\${test}\" PROPERTIES LABELS \"${labels}\")\n"
                               "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${label_script}")
endfunction()

# One folder per module; each owns its CMakeLists.txt.
foreach(module core sensor fit validate ceres cloud detect pcl sim robot refine viz task tools cli_perception cli_task cli_reliability properties package docs)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
    add_subdirectory(${module})
  endif()
endforeach()

# Every header outside pcl/ and ceres/ (those need PCL and Ceres) must also
# compile for the widest x86 target, as a -march=native build on an
# AVX-512 machine (CPATCH_NATIVE) compiles them: Eigen's packets change
# width there, and code written against the SSE2 widths can stop compiling
# (a static_assert on packet sizes did, found at stop 40). Compile only: the
# object code needs that CPU to run.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=x86-64-v4 CPATCH_HAVE_X86_64_V4)
if(CPATCH_HAVE_X86_64_V4 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  file(GLOB_RECURSE wide_isa_headers RELATIVE "${PROJECT_SOURCE_DIR}/include" CONFIGURE_DEPENDS
       "${PROJECT_SOURCE_DIR}/include/cpatch/*.hpp")
  list(FILTER wide_isa_headers EXCLUDE REGEX "^cpatch/(pcl|ceres)/")
  set(wide_isa_source "")
  foreach(header IN LISTS wide_isa_headers)
    string(APPEND wide_isa_source "#include \"${header}\"\n")
  endforeach()
  file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/wide_isa_headers.cpp" CONTENT "${wide_isa_source}")
  add_library(wide_isa_headers OBJECT "${CMAKE_CURRENT_BINARY_DIR}/wide_isa_headers.cpp")
  target_link_libraries(wide_isa_headers PRIVATE cpatch::core)
  set_target_properties(wide_isa_headers PROPERTIES UNITY_BUILD OFF)
  # -w: Eigen's own AVX-512 code warns (maybe-uninitialized) at -O2.
  target_compile_options(wide_isa_headers PRIVATE -march=x86-64-v4 -w)
endif()
