# Properties of the fit over many random inputs: rigid-motion and permutation
# invariance, determinism (runs, workspaces, thread counts), float vs double.
cpatch_add_gtest(properties_test SOURCES fit_properties_test.cpp LABELS properties)
