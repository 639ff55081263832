#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <unistd.h>

#include "cpatch/core/bound.hpp"
#include "cpatch/core/surface.hpp"
#include "cpatch/viz/ply.hpp"
#include "viz_test_support.hpp"

namespace cpatch::viz {
namespace {

using test::temp_path;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

const char* kHeader =
    "ply\nformat binary_little_endian 1.0\ncomment cpatch scene: sensor frame, metres\n"
    "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

TEST(WritePly, HeaderAndBytes) {
  PlyScene s;
  s.vertices = {Vec3f(1.0f, 0.0f, 0.0f), Vec3f(0.0f, -2.0f, 0.0f), Vec3f(0.0f, 0.0f, 0.5f)};
  s.colours = {Rgb8{255, 0, 0}, Rgb8{0, 255, 0}, Rgb8{1, 2, 3}};
  s.triangles = {{0, 1, 2}};
  const std::string path = temp_path("tri.ply");
  std::string error;
  ASSERT_TRUE(write_ply(s, path, &error)) << error;
  const std::string bytes = slurp(path);
  const std::string header = kHeader;
  ASSERT_EQ(bytes.size(), header.size() + 3 * 15 + 13);
  EXPECT_EQ(bytes.substr(0, header.size()), header);
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + header.size());
  // 1.0f = 0x3f800000, little endian; then 0.0f, 0.0f; then the colour.
  const unsigned char v0[15] = {0x00, 0x00, 0x80, 0x3f, 0, 0, 0, 0, 0, 0, 0, 0, 255, 0, 0};
  EXPECT_EQ(std::memcmp(b, v0, 15), 0);
  // -2.0f = 0xc0000000 as y of vertex 1.
  const unsigned char y1[4] = {0x00, 0x00, 0x00, 0xc0};
  EXPECT_EQ(std::memcmp(b + 15 + 4, y1, 4), 0);
  EXPECT_EQ(b[2 * 15 + 12], 1);
  EXPECT_EQ(b[2 * 15 + 14], 3);
  const unsigned char face[13] = {3, 0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0};
  EXPECT_EQ(std::memcmp(b + 45, face, 13), 0);
  std::remove(path.c_str());
}

TEST(WritePly, InvalidScenesAndPaths) {
  PlyScene s;
  s.vertices = {Vec3f::Zero()};
  s.colours = {Rgb8{}};
  s.triangles = {{0, 0, 1}};
  std::string error;
  const std::string path = temp_path("bad.ply");
  EXPECT_FALSE(write_ply(s, path, &error));
  EXPECT_NE(error.find("triangle 0 uses vertex 1"), std::string::npos) << error;
  EXPECT_FALSE(std::ifstream(path).good());
  s.triangles.clear();
  s.colours.clear();
  EXPECT_FALSE(write_ply(s, path, &error));
  EXPECT_NE(error.find("colours"), std::string::npos) << error;
  s.colours = {Rgb8{}};
  s.vertices[0].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(write_ply(s, path, &error));
  s.vertices[0].x() = 0.0f;
  ::testing::internal::CaptureStderr();
  EXPECT_FALSE(write_ply(s, "/nonexistent-cpatch-dir/s.ply", &error));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_NE(error.find("/nonexistent-cpatch-dir/s.ply"), std::string::npos) << error;
  if (std::FILE* f = std::fopen("/dev/full", "wb")) {
    std::fclose(f);
    EXPECT_FALSE(write_ply(s, "/dev/full", &error));
  }
  // An empty scene is a valid (empty) PLY.
  EXPECT_TRUE(write_ply(PlyScene{}, path, &error)) << error;
  EXPECT_NE(slurp(path).find("element vertex 0\n"), std::string::npos);
  std::remove(path.c_str());
}

TEST(PlyScene, CloudPatchGizmoAndCircleCounts) {
  OrganizedCloud cloud(3, 2);
  for (int i = 0; i < 5; ++i) cloud.points[static_cast<std::size_t>(i)] = Vec3f(0.1f * i, 0, 1);  // the 6th stays NaN
  PlyScene s;
  append_cloud(s, cloud);
  EXPECT_EQ(s.vertices.size(), 5u);
  EXPECT_EQ(s.colours[0], (Rgb8{170, 170, 170}));
  cloud.colors.assign(6, {9, 8, 7});
  append_cloud(s, cloud);
  EXPECT_EQ(s.colours.back(), (Rgb8{9, 8, 7}));
  EXPECT_EQ(s.vertices.size(), 10u);
  // Colours from an image of the same size; a different size is refused.
  EXPECT_TRUE(append_cloud(s, OrganizedView::of(cloud), Image(3, 2, Rgb8{4, 4, 4})));
  EXPECT_EQ(s.colours.back(), (Rgb8{4, 4, 4}));
  EXPECT_FALSE(append_cloud(s, OrganizedView::of(cloud), Image(2, 3)));
  EXPECT_EQ(s.vertices.size(), 15u);

  const Patchd patch(Surface<double>::elliptic_paraboloid(2.0, 4.0), Bound<double>::ellipse(0.05, 0.03),
                     RigidTransformd{Mat3d::Identity(), Vec3d(0, 0, 1)});
  const PatchMesh<double> mesh = triangulate(patch, 6, 32);
  append_patch(s, patch, PatchStatus::kSelected, 0.002, 6, 32);
  EXPECT_EQ(s.vertices.size(), 15u + mesh.vertices.size());
  EXPECT_EQ(s.triangles.size(), mesh.triangles.size());
  EXPECT_EQ(s.colours.back(), status_colour(PatchStatus::kSelected));
  // Lifted 2 mm along the normal (+z here, apex normal).
  EXPECT_NEAR(s.vertices[15].z(), mesh.vertices[0].z() + 0.002, 1e-6);

  const std::size_t v0 = s.vertices.size(), t0 = s.triangles.size();
  append_frame_gizmo(s, RigidTransformd{}, 0.05);
  EXPECT_EQ(s.vertices.size() - v0, 24u);
  EXPECT_EQ(s.triangles.size() - t0, 36u);
  append_circle(s, Circle3d{Vec3d(0, 0, 1), Vec3d(0, 0, -1), 0.1}, Rgb8{255, 255, 255}, 0.002, 72);
  EXPECT_EQ(s.vertices.size() - v0, 24u + 72u * 6u);
  EXPECT_EQ(s.triangles.size() - t0, 36u + 2u * 72u * 6u);
  // The tube stays within its radius of the circle.
  for (std::size_t i = v0 + 24; i < s.vertices.size(); ++i) {
    const Circle3d c{Vec3d(0, 0, 1), Vec3d(0, 0, -1), 0.1};
    EXPECT_NEAR(c.distance(s.vertices[i].cast<double>()), 0.002, 1e-6);
  }
  std::string why;
  EXPECT_TRUE(s.validate(&why)) << why;
  const std::string path = temp_path("scene.ply");
  ASSERT_TRUE(write_ply(s, path, &why)) << why;
  EXPECT_EQ(slurp(path).size(),
            std::string(slurp(path)).find("end_header\n") + 11 + 15 * s.vertices.size() + 13 * s.triangles.size());
  std::remove(path.c_str());
}

}  // namespace
}  // namespace cpatch::viz
