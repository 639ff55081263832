# Runs `cpatch demo --out DIR` in a fresh temporary directory and checks its
# outputs: exit 0, no stderr, a summary on stdout, every file written, and
# a result.json that passes the valve schema with a grasp.
file(REMOVE_RECURSE "${DIR}")
include("${CMAKE_CURRENT_LIST_DIR}/../support/run_cli.cmake")
run_cli_expecting_success(out "${TOOL}" demo --out "${DIR}")
if(NOT out MATCHES "valves in the scene" OR NOT out MATCHES "grasp on patch")
  message(FATAL_ERROR "unexpected summary: ${out}")
endif()
foreach(f ${FILES})
  if(NOT EXISTS "${DIR}/${f}")
    message(FATAL_ERROR "missing ${DIR}/${f}")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -DTOOL=${CMAKE_COMMAND} "-DARGS=-E|true" "-DRESULT=${DIR}/result.json"
                        -DMIN_VALVES=1 -DEXPECT_GRASP=1 -P "${CHECKER}" RESULT_VARIABLE crc OUTPUT_VARIABLE cout ERROR_VARIABLE cerr)
if(NOT crc EQUAL 0)
  message(FATAL_ERROR "result.json: ${cerr}")
endif()
message(STATUS "${out}")
