# The valve task on one simulated 640x480 frame: the whole pipeline (Stages
# I-IV with IK for every surviving candidate) and each step alone.
cpatch_add_benchmark(task_benchmark SOURCES task_benchmark.cpp LIBS cpatch::task)
