cpatch_add_gtest(detect_test
  SOURCES grid_clustering_test.cpp dominant_plane_test.cpp plane_segmentation_test.cpp segmentation_score_test.cpp
          ransac_test.cpp refinement_test.cpp cluster_models_test.cpp plane_removal_test.cpp valve_accuracy_test.cpp
  LABELS detect)

# Method III on the real mOSD learn frames (skips without CPATCH_DATA_DIR).
# Reads PCD files through cpatch::pcl, whose headers hide PCL's.
if(TARGET cpatch::pcl)
  cpatch_add_gtest(detect_mosd_test SOURCES mosd_evaluation_test.cpp LIBS cpatch::pcl LABELS detect)
endif()
