# The `cpatch segment` and `cpatch evaluate` subcommands, end to end: help,
# a successful round trip, and the error contract for bad input.
if(NOT TARGET cpatch_tool)
  return()
endif()
set(dir "${CMAKE_CURRENT_BINARY_DIR}/data")
file(MAKE_DIRECTORY "${dir}")
# Bad inputs, written at configure time: an unorganized cloud, an organized
# all-NaN cloud (with a label field, for evaluate) and a file that is no PCD.
file(WRITE "${dir}/unorganized.pcd" "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
     "WIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n0 0 1\n0.1 0 1\n0 0.1 1\n0.1 0.1 1\n")
set(nan_rows "")
foreach(i RANGE 1 12)
  string(APPEND nan_rows "nan nan nan 0\n")
endforeach()
file(WRITE "${dir}/all_nan.pcd" "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
     "WIDTH 4\nHEIGHT 3\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 12\nDATA ascii\n${nan_rows}")
file(WRITE "${dir}/garbage.pcd" "this is not a point cloud\n")

function(cli_error name code match)
  string(REPLACE ";" "|" args "${ARGN}")
  add_test(NAME cli_perception.${name}
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:cpatch_tool> "-DARGS=${args}" -DEXPECT_CODE=${code}
                   "-DEXPECT_ERROR=${match}" -P "${PROJECT_SOURCE_DIR}/tests/support/expect_cli_error.cmake")
  set_tests_properties(cli_perception.${name} PROPERTIES LABELS "unit;cli")
endfunction()

foreach(cmd segment evaluate)
  add_test(NAME cli_perception.${cmd}_help COMMAND cpatch_tool ${cmd} --help)
  set_tests_properties(cli_perception.${cmd}_help PROPERTIES LABELS "unit;cli" PASS_REGULAR_EXPRESSION "usage: cpatch ${cmd}")
  cli_error(${cmd}_missing_file 1 "missing\\.pcd" ${cmd} "${dir}/missing.pcd")
  cli_error(${cmd}_unorganized 1 "organized" ${cmd} "${dir}/unorganized.pcd")
  cli_error(${cmd}_all_nan 1 "valid points" ${cmd} "${dir}/all_nan.pcd")
  cli_error(${cmd}_not_a_pcd 1 "garbage\\.pcd" ${cmd} "${dir}/garbage.pcd")
  cli_error(${cmd}_no_input 2 "" ${cmd})
  cli_error(${cmd}_bad_method 2 "unknown --method" ${cmd} "${dir}/all_nan.pcd" --method moon)
  cli_error(${cmd}_bad_option 2 "" ${cmd} "${dir}/all_nan.pcd" --bogus)
endforeach()
cli_error(evaluate_empty_folder 1 "no file matches" evaluate "${dir}" --match "*.none")

add_test(NAME cli_perception.segment_roundtrip
         COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:cpatch_tool> "-DDIR=${dir}"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/segment_roundtrip.cmake")
set_tests_properties(cli_perception.segment_roundtrip PROPERTIES LABELS "unit;cli")
