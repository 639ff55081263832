cpatch_add_gtest(fit_test SOURCES patch_fitter_test.cpp jacobian_test.cpp fit_accuracy_test.cpp noisy_recovery_test.cpp)
target_include_directories(fit_test PRIVATE "${PROJECT_SOURCE_DIR}/tests")
