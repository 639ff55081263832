cpatch_add_gtest(fit_test SOURCES patch_fitter_test.cpp jacobian_test.cpp fit_accuracy_test.cpp noisy_recovery_test.cpp small_solvers_test.cpp
         wide_kernel_test.cpp)
