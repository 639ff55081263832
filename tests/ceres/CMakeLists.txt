if(NOT TARGET cpatch::ceres)
  return()
endif()
find_package(GTest REQUIRED)  # GTest::gmock: Ceres's manifold test matchers need it
cpatch_add_gtest(ceres_test
  SOURCES patch_pose_manifold_test.cpp ceres_residual_test.cpp ceres_patch_fitter_test.cpp fit_regression_test.cpp
  LIBS cpatch::ceres GTest::gmock)
