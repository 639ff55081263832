// Regression tests for the PCD files pcd_fuzz found crashing or exhausting
// read_pcd (reproducers in fuzz/corpus/pcd_fuzz/crash_*, replayed by every
// fuzz run): each must now be a kMalformed status with a message.

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "cpatch/pcl/pcd_io.hpp"

namespace {

std::string reproducer(const std::string& name) { return std::string(CPATCH_SOURCE_DIR) + "/fuzz/corpus/pcd_fuzz/" + name; }

void expect_malformed(const std::string& path, const std::string& words) {
  const cpatch::PcdReadResult r = cpatch::read_pcd(path);
  EXPECT_EQ(r.status, cpatch::PcdStatus::kMalformed) << r.message;
  EXPECT_NE(r.message.find(words), std::string::npos) << r.message;
  EXPECT_TRUE(r.cloud.empty());
}

// PCL 1.13's PCDReader::read segfaulted (getFieldsList on no fields).
TEST(PcdRegression, EmptyFileIsMalformed) { expect_malformed(reproducer("seed_empty"), "empty"); }
TEST(PcdRegression, HeaderWithoutFieldsIsMalformed) {
  expect_malformed(reproducer("crash_header_without_fields"), "FIELDS");
}
// A directory passed as a file.
TEST(PcdRegression, DirectoryIsMalformed) { expect_malformed(std::string(CPATCH_SOURCE_DIR) + "/fuzz", "not a regular file"); }
// binary_compressed claiming 4 GB uncompressed: PCL allocated and zeroed it
// (minutes, gigabytes) before failing.
TEST(PcdRegression, CompressedSizeClaimBeyondTheHeaderIsMalformed) {
  expect_malformed(reproducer("crash_compressed_4gb_claim"), "binary_compressed sizes");
}
// A header claiming far more points than the file holds.
TEST(PcdRegression, HeaderClaimingMorePointsThanTheFileHoldsIsMalformed) {
  expect_malformed(reproducer("seed_header_only"), "more than the file");
}

}  // namespace
