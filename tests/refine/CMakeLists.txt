# Stages, pipelines and the registry on hand-built candidates (no fitting:
# quick to compile).
cpatch_add_gtest(refine_test SOURCES stages_test.cpp pipeline_test.cpp LABELS refine)

# Batch localization and the end-to-end valve test (they include the fitter).
cpatch_add_gtest(refine_localization_test SOURCES batch_localization_test.cpp valve_end_to_end_test.cpp
                 LABELS refine)

# Replaces the global operator new to count allocations: its own executable.
cpatch_add_gtest(refine_allocation_test SOURCES allocation_test.cpp LABELS refine)
