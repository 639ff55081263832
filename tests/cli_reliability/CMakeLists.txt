# The `cpatch` tool on bad input: missing, truncated, unorganized, all-NaN
# and non-PCD files, and bad option values. Each run must exit non-zero
# (2 for usage errors, 1 for data errors) with one clear line on stderr
# naming the problem (tests/support/expect_cli_error.cmake). Only commands of this branch:
# render, segment, evaluate.

# The library's Options::validate() messages (field, value, expected).
cpatch_add_gtest(options_messages_test SOURCES options_messages_test.cpp refinement_messages_test.cpp LABELS cli)

if(NOT TARGET cpatch_tool)
  return()
endif()

set(bad "${CMAKE_CURRENT_BINARY_DIR}/bad_input")
file(MAKE_DIRECTORY "${bad}" "${bad}/empty_dir")

# Small hand-written PCD files (ASCII headers), made at configure time.
function(write_pcd name fields sizes types width height data body)
  math(EXPR points "${width} * ${height}")
  file(WRITE "${bad}/${name}.pcd"
       "# .PCD v0.7\nVERSION 0.7\nFIELDS ${fields}\nSIZE ${sizes}\nTYPE ${types}\nCOUNT 1 1 1\n"
       "WIDTH ${width}\nHEIGHT ${height}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS ${points}\nDATA ${data}\n${body}")
endfunction()
set(row "0.1 0.2 1.0\n")
string(REPEAT "${row}" 12 twelve)
string(REPEAT "nan nan nan\n" 12 twelve_nan)
write_pcd(unorganized "x y z" "4 4 4" "F F F" 12 1 ascii "${twelve}")
write_pcd(all_nan "x y z" "4 4 4" "F F F" 4 3 ascii "${twelve_nan}")
write_pcd(truncated_binary "x y z" "4 4 4" "F F F" 640 480 binary "0123456789")
write_pcd(truncated_ascii "x y z" "4 4 4" "F F F" 4 3 ascii "${row}${row}")
write_pcd(organized_no_labels "x y z" "4 4 4" "F F F" 4 3 ascii "${twelve}")
file(WRITE "${bad}/no_xyz.pcd" "# .PCD v0.7\nVERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 2\nHEIGHT 2\n"
     "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n1 2\n3 4\n5 6\n7 8\n")
file(WRITE "${bad}/not_a_pcd.pcd" "this is not a point cloud\n")
file(WRITE "${bad}/empty.pcd" "")

# cli_error(<name> <rc> <regex> <args...>)
function(cli_error name rc regex)
  string(REPLACE ";" "|" args "${ARGN}")
  add_test(NAME cli.reliability.${name}
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:cpatch_tool> "-DARGS=${args}" -DEXPECT_CODE=${rc}
                   "-DEXPECT_ERROR=${regex}" -P "${PROJECT_SOURCE_DIR}/tests/support/expect_cli_error.cmake")
  set_tests_properties(cli.reliability.${name} PROPERTIES LABELS "unit;cli")
endfunction()

# The tool itself.
# (no command at all prints the whole usage text on stderr, exit 2: not a one-liner by design)
cli_error(unknown_command 2 "unknown command 'frobnicate'" frobnicate)

# segment: data errors (1) name the file and the problem.
cli_error(segment_missing_file 1 "missing\\.pcd.*cannot open" segment "${bad}/missing.pcd")
cli_error(segment_directory 1 "empty_dir" segment "${bad}/empty_dir")
cli_error(segment_truncated_binary 1 "truncated_binary\\.pcd" segment "${bad}/truncated_binary.pcd")
cli_error(segment_truncated_ascii 1 "truncated_ascii\\.pcd" segment "${bad}/truncated_ascii.pcd")
cli_error(segment_unorganized 1 "unorganized\\.pcd.*not organized" segment "${bad}/unorganized.pcd")
cli_error(segment_all_nan 1 "all_nan\\.pcd" segment "${bad}/all_nan.pcd")
cli_error(segment_no_xyz 1 "no_xyz\\.pcd.*x, y, z" segment "${bad}/no_xyz.pcd")
cli_error(segment_not_a_pcd 1 "not_a_pcd\\.pcd" segment "${bad}/not_a_pcd.pcd")
cli_error(segment_empty_file 1 "empty\\.pcd" segment "${bad}/empty.pcd")
# segment: usage errors (2) name the option and the value.
cli_error(segment_bad_method 2 "--method 'bogus'" segment "${bad}/all_nan.pcd" --method bogus)
cli_error(segment_missing_argument 2 "missing argument CLOUD" segment)
cli_error(segment_unknown_option 2 "unknown option --frob" segment "${bad}/all_nan.pcd" --frob)
cli_error(segment_option_without_value 2 "--method needs a value" segment "${bad}/all_nan.pcd" --method)

# evaluate
cli_error(evaluate_missing_dir 1 "missing_dir: no such file" evaluate "${bad}/missing_dir")
cli_error(evaluate_no_match 1 "no file matches" evaluate "${bad}/empty_dir")
cli_error(evaluate_no_labels 1 "organized_no_labels\\.pcd.*label" evaluate "${bad}/organized_no_labels.pcd")
cli_error(evaluate_truncated 1 "truncated_binary\\.pcd" evaluate "${bad}/truncated_binary.pcd")
cli_error(evaluate_unorganized 1 "unorganized\\.pcd.*not organized" evaluate "${bad}/unorganized.pcd")
cli_error(evaluate_min_iou_range 2 "--min-iou = 0.3 is out of range \\[0.5, 1\\]" evaluate "${bad}" --min-iou 0.3)
cli_error(evaluate_min_iou_nan 2 "--min-iou expects a number, got 'nan'" evaluate "${bad}" --min-iou nan)
cli_error(evaluate_repeat_zero 2 "--repeat = 0 is out of range" evaluate "${bad}" --repeat 0)
cli_error(evaluate_repeat_fraction 2 "--repeat expects an integer, got '1.5'" evaluate "${bad}" --repeat 1.5)
cli_error(evaluate_bad_method 2 "--method 'bogus'" evaluate "${bad}" --method bogus)

# render
cli_error(render_bad_seed 2 "--seed expects a non-negative integer, got 'abc'" render --seed abc)
cli_error(render_bad_scene 2 "--scene expects .*got 'moon'" render --scene moon)
cli_error(render_missing_out_dir 2 "no/such/dir" render --out "${bad}/no/such/dir/x.pcd")
