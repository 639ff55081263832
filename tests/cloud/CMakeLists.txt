cpatch_add_gtest(cloud_test
  SOURCES organized_view_test.cpp intrinsics_estimation_test.cpp neighbourhood_test.cpp seeds_test.cpp
  LABELS cloud)
