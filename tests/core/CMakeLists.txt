cpatch_add_gtest(core_test SOURCES so3_test.cpp surface_test.cpp bound_test.cpp patch_test.cpp
                            closest_point_test.cpp patch_sampling_test.cpp
                            patch_encoding_test.cpp)
