cpatch_add_gtest(detect_test
  SOURCES grid_clustering_test.cpp dominant_plane_test.cpp plane_segmentation_test.cpp segmentation_score_test.cpp
          ransac_test.cpp refinement_test.cpp cluster_models_test.cpp
  LABELS detect)
target_include_directories(detect_test PRIVATE "${PROJECT_SOURCE_DIR}/tests")
