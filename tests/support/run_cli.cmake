# include()d by the CLI check scripts (cmake -P): runs a command that must
# succeed quietly, exit 0 and nothing on stderr, and returns its stdout in
# out_var.
function(run_cli_expecting_success out_var)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "exit code ${rc}: ${err}")
  endif()
  if(NOT err STREQUAL "")
    message(FATAL_ERROR "unexpected stderr: ${err}")
  endif()
  set(${out_var} "${out}" PARENT_SCOPE)
endfunction()
