// Regression tests for the PCD files pcd_fuzz found crashing or exhausting
// read_pcd (reproducers in fuzz/corpus/pcd_fuzz/crash_*, replayed by every
// fuzz run): each must now be a kMalformed status with a message.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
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

// PCL 1.13's readHeader keeps SIZE 2 for the offsets but a second FIELDS line
// resets the types to FLOAT32: readBodyASCII wrote 4 bytes into 2-byte slots,
// past the end of the data buffer ("double free or corruption" a few inputs
// later; ASan does not see it, PCL is not instrumented; valgrind does).
// Refused by the header pre-check (FIELDS twice).
TEST(PcdRegression, FieldsLineAfterSizeIsMalformed) {
  expect_malformed(reproducer("crash_fields_after_size"), "not a PCD file");
}
// A negative SIZE wrapped the unsigned offsets: readBodyASCII wrote ~4 GB
// past the buffer (segfault).
TEST(PcdRegression, NegativeSizeIsMalformed) { expect_malformed(reproducer("crash_negative_size"), "not a PCD file"); }

// "SIZE -4<junk> 4 4": PCL parsed -4, 0, 0 (point_step 0xfffffffc) and
// readHeader allocated and zeroed 4 * 0xfffffffc bytes (killed by the OOM
// killer; ASan: allocation-size-too-big in readHeader).
TEST(PcdRegression, SizeWordThatIsNoNumberIsMalformed) {
  expect_malformed(reproducer("crash_size_junk_16gb_claim"), "not a PCD file");
}

std::string write_temp(const std::string& name, const std::string& bytes) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

/// Writes `bytes` as a temporary PCD file, expects read_pcd to refuse it
/// with a message containing `words`, and removes the file.
void expect_text_malformed(const std::string& name, const std::string& bytes, const std::string& words) {
  const std::string path = write_temp(name, bytes);
  expect_malformed(path, words);
  std::remove(path.c_str());
}

// The layout check must keep what PCL writes: padding fields "_" and COUNT > 1.
TEST(PcdRegression, PaddingAndCountedFieldsStillRead) {
  std::string data;
  for (int i = 0; i < 4; ++i) {
    const float xyz[3] = {0.1f * float(i), -0.2f, 1.0f + float(i)};
    const std::uint8_t pad[4] = {0, 0, 0, 0};
    const float n[2] = {0.5f, 0.25f};
    data.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
    data.append(reinterpret_cast<const char*>(pad), sizeof pad);
    data.append(reinterpret_cast<const char*>(n), sizeof n);
  }
  const std::string path = write_temp("cpatch_pcd_padding.pcd",
                                      "VERSION 0.7\nFIELDS x y z _ n\nSIZE 4 4 4 1 4\nTYPE F F F U F\nCOUNT 1 1 1 4 2\n"
                                      "WIDTH 2\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA binary\n" + data);
  const cpatch::PcdReadResult r = cpatch::read_pcd(path);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.cloud.size(), 4u);
  EXPECT_FLOAT_EQ(r.cloud.points[3].x(), 0.3f);
  EXPECT_FLOAT_EQ(r.cloud.points[3].z(), 4.0f);
  std::remove(path.c_str());
}

// A COUNT below 1 (PCL 1.13 would drop the field and go on).
TEST(PcdRegression, FieldWithCountBelowOneIsMalformed) {
  expect_text_malformed("cpatch_pcd_count0.pcd",
                        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 0 1\nWIDTH 2\nHEIGHT 2\n"
                        "POINTS 4\nDATA ascii\n1 2\n3 4\n5 6\n7 8\n",
                        "not a PCD file");
}

// SIZE 1 with TYPE F is no PCL type (readHeader gives datatype 255): the
// layout check PCL's result goes through after readHeader refuses it.
TEST(PcdRegression, SizeTypePairWithoutTypeIsMalformed) {
  expect_text_malformed("cpatch_pcd_size1f.pcd",
                        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 1\nTYPE F F F\nWIDTH 2\nHEIGHT 2\n"
                        "POINTS 4\nDATA ascii\n1 2 3\n3 4 5\n5 6 7\n7 8 9\n",
                        "SIZE/TYPE");
}

// The header checks must keep real frames readable (skipped without the data).
TEST(PcdRegression, RealFramesStillRead) {
  const std::string dir = CPATCH_DATA_DIR;
  int read = 0;
  for (const std::string name : {"mosd/learn0.pcd", "table_scene_mug_stereo_textured.pcd"}) {
    if (!std::ifstream(dir + "/" + name).good()) continue;
    const cpatch::PcdReadResult r = cpatch::read_pcd(dir + "/" + name);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(r.cloud.width, 640);
    EXPECT_EQ(r.cloud.height, 480);
    ++read;
  }
  if (read == 0) GTEST_SKIP() << "no real frames under " << dir;
}

// pcd_fuzz (crash_float_label_beyond_uint32): a label field of TYPE F
// holding 1.4e10. Casting it to uint32 was undefined behaviour (UBSan).
// Values no uint32 holds now read as label 0, like negative and NaN ones.
TEST(PcdRegression, LabelsBeyondUint32ReadAsZero) {
  const cpatch::PcdReadResult fuzzed = cpatch::read_pcd(reproducer("crash_float_label_beyond_uint32"));
  EXPECT_TRUE(fuzzed.ok() || !fuzzed.message.empty());
  const std::string path = write_temp("cpatch_pcd_float_labels.pcd",
                                      "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                                      "WIDTH 3\nHEIGHT 2\nPOINTS 6\nDATA ascii\n"
                                      "0 0 1 1.5e10\n0 0 1 -3\n0 0 1 nan\n0 0 1 7\n0 0 1 16777216\n0 0 1 4294967296\n");
  const cpatch::PcdReadResult r = cpatch::read_pcd(path);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.cloud.labels.size(), 6u);
  EXPECT_EQ(r.cloud.labels[0], 0u);
  EXPECT_EQ(r.cloud.labels[1], 0u);
  EXPECT_EQ(r.cloud.labels[2], 0u);
  EXPECT_EQ(r.cloud.labels[3], 7u);
  EXPECT_EQ(r.cloud.labels[4], 16777216u);
  EXPECT_EQ(r.cloud.labels[5], 0u);  // 2^32
  std::remove(path.c_str());
}

}  // namespace
