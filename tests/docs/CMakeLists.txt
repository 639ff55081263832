# The public API documentation builds without a single Doxygen warning.
find_program(DOXYGEN_EXECUTABLE doxygen)
if(DOXYGEN_EXECUTABLE)
  add_test(NAME docs.doxygen_without_warnings
           COMMAND ${CMAKE_COMMAND} -DDOXYGEN=${DOXYGEN_EXECUTABLE} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DOUT_DIR=${PROJECT_BINARY_DIR}/docs -P ${CMAKE_CURRENT_SOURCE_DIR}/run_doxygen.cmake)
  set_tests_properties(docs.doxygen_without_warnings PROPERTIES LABELS "docs" TIMEOUT 300)
endif()
