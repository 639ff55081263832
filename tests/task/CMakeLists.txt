# The valve task on simulated frames (detection, patches, refinement, grasp)
# and its parts (patch status, timings, success criteria).
cpatch_add_gtest(task_test SOURCES valve_task_test.cpp LIBS cpatch::task LABELS task)
