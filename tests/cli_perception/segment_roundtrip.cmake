# Renders a table scene, segments it with --labels-out and --json, and
# checks the outputs: exit 0, one summary line on stdout, nothing on
# stderr, an organized 640x480 label PCD and JSON with at least one object.
execute_process(COMMAND "${TOOL}" render --scene table --seed 2 --out "${DIR}/table.pcd"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "render failed (${rc}): ${err}")
endif()
execute_process(COMMAND "${TOOL}" segment "${DIR}/table.pcd" --labels-out "${DIR}/labels.pcd" --json "${DIR}/seg.json"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT err STREQUAL "")
  message(FATAL_ERROR "segment failed (${rc}): ${err}")
endif()
if(NOT out MATCHES "640x480, [1-9][0-9]* objects \\(plane-clusters\\)")
  message(FATAL_ERROR "unexpected summary: ${out}")
endif()
file(STRINGS "${DIR}/labels.pcd" header LIMIT_COUNT 11)
string(JOIN "\n" header ${header})
if(NOT header MATCHES "WIDTH 640" OR NOT header MATCHES "HEIGHT 480" OR NOT header MATCHES "FIELDS label")
  message(FATAL_ERROR "label PCD header: ${header}")
endif()
file(READ "${DIR}/seg.json" json)
string(JSON n LENGTH "${json}" clusters)
string(JSON method GET "${json}" method)
if(n LESS 1 OR NOT method STREQUAL "plane-clusters")
  message(FATAL_ERROR "JSON: ${n} clusters, method ${method}")
endif()
# The same frame scores against its own ground truth (sim labels follow mOSD's layout).
execute_process(COMMAND "${TOOL}" evaluate "${DIR}/table.pcd" --quiet --repeat 1
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT err STREQUAL "" OR NOT out MATCHES "^plane-clusters: 1 frames, precision")
  message(FATAL_ERROR "evaluate (${rc}): ${out} ${err}")
endif()
message(STATUS "${out}")
