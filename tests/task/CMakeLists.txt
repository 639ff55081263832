# The valve task on simulated frames (detection, patches, refinement, grasp)
# and its parts (patch status, timings, success criteria); the object-grasp
# task on a simulated table and, when present, the real Kinect frames.
cpatch_add_gtest(task_test SOURCES valve_task_test.cpp LIBS cpatch::task LABELS task)
if(TARGET cpatch::pcl)
  cpatch_add_gtest(task_object_grasp_test SOURCES object_grasp_test.cpp LIBS cpatch::task cpatch::pcl LABELS task)
endif()
