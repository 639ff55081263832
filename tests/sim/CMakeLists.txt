cpatch_add_gtest(sim_test
  SOURCES random_test.cpp intersect_test.cpp renderer_test.cpp depth_noise_test.cpp scenes_test.cpp
          ground_truth_test.cpp
  LABELS sim)

# The `cpatch render` subcommand, end to end (only when the tool is built).
if(TARGET cpatch_tool)
  set(render_out "${CMAKE_CURRENT_BINARY_DIR}/render_out")
  file(MAKE_DIRECTORY "${render_out}")
  add_test(NAME sim.tool.render_valve
           COMMAND cpatch_tool render --scene valve --seed 3 --out "${render_out}/valve3.pcd")
  set_tests_properties(sim.tool.render_valve PROPERTIES LABELS "unit;sim"
                       PASS_REGULAR_EXPRESSION "^wrote .*valve3\\.pcd \\(640x480, [0-9]+ points\\) and .*valve3\\.json\n$")
  add_test(NAME sim.tool.render_experiment_dir
           COMMAND cpatch_tool render --scene experiment:7 --seed 5 --out "${render_out}")
  set_tests_properties(sim.tool.render_experiment_dir PROPERTIES LABELS "unit;sim"
                       PASS_REGULAR_EXPRESSION "experiment_7_seed5\\.pcd")
  foreach(bad "--scene|moon" "--scene|experiment:50" "--scene|experiment:x" "--seed|-1" "--seed|1.5"
              "--noise|loud" "--out|${render_out}/missing/dir" "--bogus")
    string(REGEX REPLACE "[^A-Za-z0-9]+" "_" bad_name "${bad}")
    add_test(NAME sim.tool.render_rejects${bad_name}
             COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:cpatch_tool> "-DARGS=render|${bad}"
                     -P "${CMAKE_CURRENT_SOURCE_DIR}/expect_usage_error.cmake")
    set_tests_properties(sim.tool.render_rejects${bad_name} PROPERTIES LABELS "unit;sim")
  endforeach()
endif()
