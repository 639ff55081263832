# The task subcommands (valve, demo, experiment, grasp) as a user runs them:
# the binary with real arguments, its exit code, stdout/stderr and outputs.
if(NOT TARGET cpatch_tool)
  return()
endif()
set(out "${CMAKE_CURRENT_BINARY_DIR}/out")
file(MAKE_DIRECTORY "${out}")
set(tool $<TARGET_FILE:cpatch_tool>)
set(checks "${CMAKE_CURRENT_SOURCE_DIR}")
set(error_check "${PROJECT_SOURCE_DIR}/tests/support/expect_cli_error.cmake")

# Bad clouds, written at configure time: an unorganized (height 1) cloud
# and an organized one with every point NaN.
file(WRITE "${out}/unorganized.pcd"
     "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 1\n"
     "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n0 0 1\n0.1 0 1\n0 0.1 1\n0.1 0.1 1\n")
set(nan_rows "")
foreach(i RANGE 15)
  string(APPEND nan_rows "nan nan nan\n")
endforeach()
file(WRITE "${out}/all_nan.pcd"
     "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4\nHEIGHT 4\n"
     "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 16\nDATA ascii\n${nan_rows}")

# A valve frame for `cpatch valve`, rendered by `cpatch render` (fixture).
add_test(NAME cli_task.render_valve_frame COMMAND cpatch_tool render --scene valve --seed 3 --out "${out}/valve.pcd")
set_tests_properties(cli_task.render_valve_frame PROPERTIES FIXTURES_SETUP valve_frame LABELS "unit;cli_task")

function(cli_task_test name)
  add_test(NAME cli_task.${name} COMMAND ${ARGN})
  set_tests_properties(cli_task.${name} PROPERTIES LABELS "unit;cli_task")
endfunction()

# valve: the schema, both methods.
foreach(mode patches baseline)
  set(extra "")
  if(mode STREQUAL "baseline")
    set(extra "|--baseline")
  endif()
  cli_task_test(valve_schema_${mode} ${CMAKE_COMMAND} -DTOOL=${tool}
                "-DARGS=valve|${out}/valve.pcd|--out|${out}/valve_${mode}.json${extra}"
                "-DRESULT=${out}/valve_${mode}.json" -DMIN_VALVES=1 -P "${checks}/check_valve_result.cmake")
  set_tests_properties(cli_task.valve_schema_${mode} PROPERTIES FIXTURES_REQUIRED valve_frame)
endforeach()

# valve: data errors exit 1 with one line.
foreach(job "missing|${out}/no_such_file.pcd|cannot open"
            "unorganized|${out}/unorganized.pcd|organized"
            "all_nan|${out}/all_nan.pcd|no valid points")
  string(REPLACE "|" ";" job "${job}")
  list(GET job 0 name)
  list(GET job 1 file)
  list(SUBLIST job 2 -1 patterns)
  string(REPLACE ";" "|" pattern "${patterns}")
  cli_task_test(valve_rejects_${name} ${CMAKE_COMMAND} -DTOOL=${tool}
                "-DARGS=valve|${file}|--out|${out}/rejected_${name}.json" "-DRESULT=${out}/rejected_${name}.json"
                "-DEXPECT_ERROR=${pattern}" -DEXPECT_CODE=1 -P "${error_check}")
endforeach()

# Usage errors exit 2 with one line.
foreach(bad "valve" "valve|${out}/valve.pcd" "valve|${out}/valve.pcd|--out|x.json|--hand-radius|0"
            "valve|${out}/valve.pcd|--out|x.json|--hand-radius|abc" "valve|${out}/valve.pcd|--out|x.json|--turn-deg|400"
            "valve|${out}/valve.pcd|--out|x.json|--robot|r2d2" "valve|${out}/valve.pcd|--out|x.json|--base-pose|1,2,3"
            "valve|${out}/valve.pcd|--out|x.json|--bogus" "valve|${out}/valve.pcd|--out|x.json|--approach|sideways"
            "experiment|valves|--approach|face-on" "demo|--seed|-3" "demo|--hand-radius|-1" "demo|extra"
            "experiment" "experiment|tables" "experiment|valves|--baseline" "experiment|valves|--scenes|garden"
            "grasp" "grasp|x.pcd")
  # The name leaves out the build directory, so it is the same in every build.
  string(REPLACE "${out}/" "" bad_name "${bad}")
  string(REGEX REPLACE "[^A-Za-z0-9]+" "_" bad_name "${bad_name}")
  cli_task_test(usage_${bad_name} ${CMAKE_COMMAND} -DTOOL=${tool} "-DARGS=${bad}" -P "${error_check}")
endforeach()

# An out-of-range or malformed --sets names the option.
foreach(bad "0" "101" "x")
  cli_task_test(usage_experiment_valves_sets_${bad} ${CMAKE_COMMAND} -DTOOL=${tool}
                "-DARGS=experiment|valves|--sets|${bad}" "-DEXPECT_ERROR=option --sets" -P "${error_check}")
endforeach()

# --help of each command: exit 0, the synopsis on stdout.
foreach(cmd valve demo experiment grasp)
  cli_task_test(help_${cmd} cpatch_tool ${cmd} --help)
  set_tests_properties(cli_task.help_${cmd} PROPERTIES PASS_REGULAR_EXPRESSION "${cmd}")
endforeach()

# experiment: both kinds of scene, end to end. Measured patches standard
# successes (seed 2016): 47/50 clean, 46/50 plant-wall; each bound is one under.
foreach(scenes_min "clean|46" "plant-wall|45")
  string(REPLACE "|" ";" pair "${scenes_min}")
  list(GET pair 0 scenes)
  list(GET pair 1 min)
  cli_task_test(experiment_${scenes} ${CMAKE_COMMAND} -DTOOL=${tool} "-DDIR=${out}/experiment_${scenes}"
                -DSCENES=${scenes} -DMIN_PATCHES=${min} -P "${checks}/check_experiment.cmake")
endforeach()

# experiment --sets: two sets added up (seeds 2017 and 2018, clean walls).
# Measured: 92/100 patches standard successes; the bound is two under.
cli_task_test(experiment_two_sets ${CMAKE_COMMAND} -DTOOL=${tool} "-DDIR=${out}/experiment_two_sets" -DSCENES=clean
              -DSEED=2017 -DSETS=2 -DMIN_PATCHES=90 -P "${checks}/check_experiment.cmake")

# demo: runs in a temporary directory with no arguments but --out.
cli_task_test(demo_outputs ${CMAKE_COMMAND} -DTOOL=${tool} "-DDIR=${out}/demo"
              "-DFILES=scene.pcd;truth.json;result.json;overlay.png;scene.ply" "-DCHECKER=${checks}/check_valve_result.cmake"
              -P "${checks}/check_demo.cmake")
