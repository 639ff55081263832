# Runs TOOL with ARGS ("|"-separated) and requires the cpatch tool's error
# contract: exit code EXPECT_CODE (1: bad data, 2: bad usage; default 2),
# nothing on stdout, exactly one line on stderr that starts with
# "cpatch[ <command>]: " and carries no crash or library console message
# (no "terminate called", no stack trace, no [pcl::...]), matching
# EXPECT_ERROR when given (what was wrong: the file, the option or the
# value), and no RESULT file written (when given).
string(REPLACE "|" ";" args "${ARGS}")
if(NOT DEFINED EXPECT_CODE)
  set(EXPECT_CODE 2)
endif()
if(RESULT)
  file(REMOVE "${RESULT}")
endif()
execute_process(COMMAND "${TOOL}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
if(NOT rc STREQUAL "${EXPECT_CODE}")
  message(FATAL_ERROR "expected exit code ${EXPECT_CODE}, got '${rc}' (stderr: ${err})")
endif()
if(NOT out STREQUAL "")
  message(FATAL_ERROR "expected no stdout, got: ${out}")
endif()
string(REGEX MATCHALL "\n" newlines "${err}")
list(LENGTH newlines n)
if(NOT n EQUAL 1 OR NOT err MATCHES "\n$")
  message(FATAL_ERROR "expected one line on stderr, got ${n}: ${err}")
endif()
if(err MATCHES "terminate called|Aborted|\\[pcl::|Segmentation fault|what\\(\\)")
  message(FATAL_ERROR "stderr carries a crash or library console message: ${err}")
endif()
if(NOT err MATCHES "^cpatch( [a-z]+)?: ")
  message(FATAL_ERROR "stderr line does not start with 'cpatch[ <command>]: ': ${err}")
endif()
if(DEFINED EXPECT_ERROR AND NOT err MATCHES "${EXPECT_ERROR}")
  message(FATAL_ERROR "stderr does not match '${EXPECT_ERROR}': ${err}")
endif()
if(RESULT AND EXISTS "${RESULT}")
  message(FATAL_ERROR "${RESULT} written despite the error")
endif()
message(STATUS "rc ${rc}, stderr: ${err}")
