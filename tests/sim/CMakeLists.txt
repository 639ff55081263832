cpatch_add_gtest(sim_test
  SOURCES random_test.cpp intersect_test.cpp renderer_test.cpp depth_noise_test.cpp scenes_test.cpp
          ground_truth_test.cpp
  LABELS sim)

# Rendered clouds survive the PCD writer and reader (cpatch::pcl hides PCL's
# headers, so this test's own translation unit stays PCL-free).
if(TARGET cpatch::pcl)
  cpatch_add_gtest(sim_pcd_test SOURCES render_pcd_test.cpp LIBS cpatch::pcl LABELS sim)
endif()

# The `cpatch render` subcommand, end to end (only when the tool is built).
if(TARGET cpatch_tool)
  set(render_out "${CMAKE_CURRENT_BINARY_DIR}/render_out")
  file(MAKE_DIRECTORY "${render_out}")
  foreach(job "valve|valve3|1" "plant|plant2|1" "table|table1|0" "experiment:7|experiment7|1"
              "plant-experiment:7|plant_experiment7|1")
    string(REPLACE "|" ";" job "${job}")
    list(GET job 0 scene)
    list(GET job 1 stem)
    list(GET job 2 valves)
    add_test(NAME sim.tool.render_${stem}
             COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:cpatch_tool>
                     "-DARGS=render|--scene|${scene}|--seed|3|--out|${render_out}/${stem}.pcd"
                     "-DOUT_PCD=${render_out}/${stem}.pcd" -DEXPECT_VALVES=${valves} -P "${CMAKE_CURRENT_SOURCE_DIR}/check_render_output.cmake")
    set_tests_properties(sim.tool.render_${stem} PROPERTIES LABELS "unit;sim")
  endforeach()
  add_test(NAME sim.tool.render_into_directory
           COMMAND cpatch_tool render --scene experiment:7 --seed 5 --out "${render_out}")
  set_tests_properties(sim.tool.render_into_directory PROPERTIES LABELS "unit;sim"
                       PASS_REGULAR_EXPRESSION "experiment_7_seed5\\.pcd")
  foreach(bad "--scene|moon" "--scene|experiment:50" "--scene|experiment:x" "--scene|plant-experiment:-1"
              "--scene|plant-experiment:" "--seed|-1" "--seed|1.5"
              "--noise|loud" "--out|${render_out}/missing/dir" "--bogus")
    # The name leaves out the build directory, so it is the same in every build.
    string(REPLACE "${render_out}/" "" bad_name "${bad}")
    string(REGEX REPLACE "[^A-Za-z0-9]+" "_" bad_name "${bad_name}")
    add_test(NAME sim.tool.render_rejects${bad_name}
             COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:cpatch_tool> "-DARGS=render|${bad}"
                     -P "${PROJECT_SOURCE_DIR}/tests/support/expect_cli_error.cmake")
    set_tests_properties(sim.tool.render_rejects${bad_name} PROPERTIES LABELS "unit;sim")
  endforeach()
endif()
