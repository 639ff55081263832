#include "cpatch/pcl/label_pcd.hpp"

#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

namespace cpatch {
namespace {

std::string temp_path(const char* name) { return ::testing::TempDir() + name; }

TEST(LabelPcd, WritesAnOrganizedLabelOnlyCloud) {
  std::vector<std::uint32_t> labels(640 * 480, 0);
  for (std::size_t i = 0; i < labels.size(); i += 7) labels[i] = std::uint32_t(i % 5);
  labels.back() = 4000000000u;
  const std::string path = temp_path("labels.pcd");
  const PcdWriteResult w = write_label_pcd(path, 640, 480, labels);
  ASSERT_TRUE(w.ok()) << w.message;
  pcl::PointCloud<pcl::Label> back;
  ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
  EXPECT_EQ(back.width, 640u);
  EXPECT_EQ(back.height, 480u);
  for (std::size_t i = 0; i < labels.size(); ++i) ASSERT_EQ(back.points[i].label, labels[i]) << i;
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile(path, blob), 0);
  ASSERT_EQ(blob.fields.size(), 1u);  // label is the only field
  EXPECT_EQ(blob.fields[0].name, "label");
  EXPECT_EQ(blob.fields[0].datatype, pcl::PCLPointField::UINT32);
  std::remove(path.c_str());
}

TEST(LabelPcd, BadInput) {
  std::vector<std::uint32_t> labels(10, 1);
  EXPECT_EQ(write_label_pcd(temp_path("a.pcd"), 4, 4, labels).status, PcdStatus::kWriteFailed);
  EXPECT_EQ(write_label_pcd(temp_path("a.pcd"), 0, 10, labels).status, PcdStatus::kWriteFailed);
  const PcdWriteResult r = write_label_pcd("/nonexistent/dir/labels.pcd", 10, 1, labels);
  EXPECT_EQ(r.status, PcdStatus::kWriteFailed);
  EXPECT_NE(r.message.find("/nonexistent/dir/labels.pcd"), std::string::npos);
}

}  // namespace
}  // namespace cpatch
