#include "cpatch/pcl/pcd_io.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

namespace cpatch {
namespace {

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(PcdIo, FilesThatAreNoPcd) {
  // PCL 1.13's reader crashed on the first one; each must come back as kMalformed.
  for (const std::string& text :
       {std::string("this is not a point cloud\n"), std::string(), std::string("FIELDS x y z\nDATA ascii\n"),
        std::string("VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 1\n"),
        std::string("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA lzma\n0 0 1\n")}) {
    const PcdReadResult r = read_pcd(write_file("cpatch_pcd_io_bad.pcd", text));
    EXPECT_EQ(r.status, PcdStatus::kMalformed) << text;
    EXPECT_NE(r.message.find("cpatch_pcd_io_bad.pcd"), std::string::npos);
    EXPECT_EQ(r.message.find('\n'), std::string::npos);
  }
  EXPECT_EQ(read_pcd(::testing::TempDir() + "cpatch_no_such_file.pcd").status, PcdStatus::kFileNotFound);
}

TEST(PcdIo, SmallAsciiClouds) {
  const std::string header = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  const PcdReadResult grid = read_pcd(write_file(
      "cpatch_pcd_io_grid.pcd",
      header + "WIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n0 0 1\n0.1 0 1\nnan nan nan\n0.1 0.1 1\n"));
  ASSERT_TRUE(grid.ok()) << grid.message;
  EXPECT_EQ(grid.cloud.width, 2);
  EXPECT_EQ(grid.cloud.height, 2);
  EXPECT_FALSE(grid.cloud.points[2].allFinite());  // nan stays a hole
  const PcdReadResult row = read_pcd(
      write_file("cpatch_pcd_io_row.pcd", header + "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0 0 1\n0.1 0 1\n"));
  EXPECT_EQ(row.status, PcdStatus::kNotOrganized);
  PcdReadOptions any;
  any.require_organized = false;
  EXPECT_TRUE(read_pcd(::testing::TempDir() + "cpatch_pcd_io_row.pcd", any).ok());
}

}  // namespace
}  // namespace cpatch
