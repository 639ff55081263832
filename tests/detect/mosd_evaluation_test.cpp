// Method III (plane-clusters) on the real Kinect frames of mOSD's learn set
// with the matching rule: a ground-truth part of >= 300 points is
// found when one cluster overlaps it with IoU >= 0.5; precision = clusters
// matching some part / all clusters. Skips when CPATCH_DATA_DIR has no
// mosd/learn*.pcd.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "cpatch/detect/segmentation_method.hpp"
#include "cpatch/detect/segmentation_score.hpp"
#include "cpatch/pcl/pcd_io.hpp"

namespace cpatch {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> learn_frames() {
  std::vector<std::string> out;
  std::error_code ec;
  const fs::path dir = fs::path(CPATCH_DATA_DIR) / "mosd";
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("learn", 0) == 0 && e.path().extension() == ".pcd") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

SegmentationScore evaluate(SegmentationMethod method, const std::vector<std::string>& frames) {
  SegmentationScore total;
  for (const auto& path : frames) {
    const PcdReadResult cloud = read_pcd(path);
    EXPECT_TRUE(cloud.ok()) << cloud.message;
    if (!cloud.ok()) continue;
    EXPECT_TRUE(cloud.cloud.has_labels()) << path;
    const SegmentationRun run = run_segmentation(OrganizedView::of(cloud.cloud), method);
    EXPECT_TRUE(run.ok()) << path << ": " << run.message;
    const SegmentationScore s = score_segmentation(cloud.cloud.labels, run.objects.label_image());
    EXPECT_TRUE(s.ok()) << s.message;
    total += s;
  }
  return total;
}

TEST(MosdEvaluation, MethodThreeOnTheLearnFrames) {
  const auto frames = learn_frames();
  if (frames.empty()) GTEST_SKIP() << "no mosd/learn*.pcd under " << CPATCH_DATA_DIR;
  const SegmentationScore s = evaluate(SegmentationMethod::kPlaneClusters, frames);
  // Measured on the 16 learn frames: 67 of 71 parts found, 68 of 70 clusters
  // matched: precision 0.971, recall 0.944, F1 0.957. The bounds allow one
  // part or cluster less; F1 >= 0.95 is the target.
  EXPECT_EQ(s.parts, 71u);
  EXPECT_GE(s.parts_found, 66u);
  EXPECT_GE(s.precision(), 0.955);
  EXPECT_GE(s.recall(), 0.929);
  EXPECT_GE(s.f1(), 0.95) << "P " << s.precision() << " R " << s.recall();
}

TEST(MosdEvaluation, ConvexPartsBeatPlainClusters) {
  const auto frames = learn_frames();
  if (frames.empty()) GTEST_SKIP() << "no mosd/learn*.pcd under " << CPATCH_DATA_DIR;
  // Plain Euclidean clusters above the plane merge touching objects (the
  // paper's baseline): the convex split must do clearly better.
  const SegmentationScore plain = evaluate(SegmentationMethod::kPlaneEuclidean, frames);
  const SegmentationScore parts = evaluate(SegmentationMethod::kPlaneClusters, frames);
  EXPECT_GT(parts.f1(), plain.f1() + 0.05) << "plain " << plain.f1() << " parts " << parts.f1();
}

}  // namespace
}  // namespace cpatch
