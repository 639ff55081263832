cpatch_add_gtest(validate_test SOURCES validation_test.cpp)
target_include_directories(validate_test PRIVATE "${PROJECT_SOURCE_DIR}/tests")
