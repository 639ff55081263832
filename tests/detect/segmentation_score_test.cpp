#include "cpatch/detect/segmentation_score.hpp"

#include <gtest/gtest.h>

namespace cpatch {
namespace {

// Ground truth: 0 invalid, 1 table, parts 20 (400 pts), 21 (350 pts), 30 (100 pts).
std::vector<std::uint32_t> truth() {
  std::vector<std::uint32_t> t(2000, 1);
  for (int i = 0; i < 100; ++i) t[i] = 0;
  for (int i = 100; i < 500; ++i) t[i] = 20;
  for (int i = 500; i < 850; ++i) t[i] = 21;
  for (int i = 850; i < 950; ++i) t[i] = 30;
  return t;
}

TEST(SegmentationScore, PerfectSegmentation) {
  const auto t = truth();
  std::vector<std::uint32_t> p(t.size(), 0);
  for (int i = 100; i < 500; ++i) p[i] = 1;
  for (int i = 500; i < 850; ++i) p[i] = 2;
  for (int i = 850; i < 950; ++i) p[i] = 3;
  const SegmentationScore s = score_segmentation(t, p);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s.parts, 2u);  // part 30 is below min_part_size
  EXPECT_EQ(s.parts_found, 2u);
  EXPECT_EQ(s.clusters, 3u);
  EXPECT_EQ(s.clusters_matched, 3u);  // the cluster on the small part still counts as correct
  EXPECT_DOUBLE_EQ(s.f1(), 1.0);
}

TEST(SegmentationScore, MergedPartsAndFalseClusters) {
  const auto t = truth();
  std::vector<std::uint32_t> p(t.size(), 0);
  for (int i = 100; i < 850; ++i) p[i] = 7;      // 20 and 21 merged: IoU 400/750 and 350/750
  for (int i = 1000; i < 1300; ++i) p[i] = 9;    // on the table
  SegmentationScore s = score_segmentation(t, p);
  EXPECT_EQ(s.parts_found, 1u);                  // 20 has IoU 0.53, 21 has 0.47
  EXPECT_EQ(s.clusters_matched, 1u);
  EXPECT_DOUBLE_EQ(s.precision(), 0.5);
  EXPECT_DOUBLE_EQ(s.recall(), 0.5);
  EXPECT_DOUBLE_EQ(s.f1(), 0.5);
  SegmentationScore total = s;
  total += s;
  EXPECT_EQ(total.parts, 4u);
  EXPECT_DOUBLE_EQ(total.f1(), 0.5);
}

TEST(SegmentationScore, IouExactlyOneHalfCounts) {
  std::vector<std::uint32_t> t(1000, 1), p(1000, 0);
  for (int i = 0; i < 400; ++i) t[i] = 20;
  for (int i = 0; i < 200; ++i) p[i] = 1;  // IoU 200 / 400
  EXPECT_EQ(score_segmentation(t, p).parts_found, 1u);
  for (int i = 0; i < 199; ++i) p[i] = 1;
  p[199] = 0;
  EXPECT_EQ(score_segmentation(t, p).parts_found, 0u);
}

TEST(SegmentationScore, EmptyAndBadInput) {
  const std::vector<std::uint32_t> table(100, 1), none(100, 0);
  const SegmentationScore s = score_segmentation(table, none);
  EXPECT_EQ(s.parts, 0u);
  EXPECT_EQ(s.clusters, 0u);
  EXPECT_DOUBLE_EQ(s.f1(), 1.0);  // nothing to find, nothing claimed
  EXPECT_EQ(score_segmentation(table, std::vector<std::uint32_t>(99, 0)).status, ScoreStatus::kSizeMismatch);
  SegmentationScoreOptions o;
  o.min_iou = 0.3;  // would allow one part to match several clusters
  EXPECT_EQ(score_segmentation(table, none, o).status, ScoreStatus::kInvalidOptions);
}

}  // namespace
}  // namespace cpatch
