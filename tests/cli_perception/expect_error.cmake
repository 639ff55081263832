# Runs TOOL with ARGS ("|"-separated) and requires the cpatch tool's error
# contract: exit code CODE (1 data error, 2 usage error), nothing on stdout,
# exactly one line on stderr (so no PCL console output either), and, when
# given, that line matching MATCH.
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND "${TOOL}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL CODE)
  message(FATAL_ERROR "expected exit code ${CODE}, got '${rc}' (stderr: ${err})")
endif()
if(NOT out STREQUAL "")
  message(FATAL_ERROR "expected no stdout, got: ${out}")
endif()
string(REGEX MATCHALL "\n" newlines "${err}")
list(LENGTH newlines n)
if(NOT n EQUAL 1 OR NOT err MATCHES "\n$")
  message(FATAL_ERROR "expected one line on stderr, got: ${err}")
endif()
if(DEFINED MATCH AND NOT err MATCHES "${MATCH}")
  message(FATAL_ERROR "stderr does not match '${MATCH}': ${err}")
endif()
message(STATUS "stderr: ${err}")
