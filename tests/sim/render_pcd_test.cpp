#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "cpatch/pcl/pcd_io.hpp"
#include "cpatch/sim/plant_wall.hpp"
#include "cpatch/sim/renderer.hpp"

namespace cpatch::sim {
namespace {

TEST(RenderPcd, RoundTripKeepsPointsNaNsLabelsAndColours) {
  const SceneResult scene = make_plant_wall_scene({});
  ASSERT_TRUE(scene.ok());
  RenderOptions o;
  o.noise = DepthNoiseOptions::harsh();
  const RenderResult r = render(scene.scene, scene.scene.T_world_sensor_default, PinholeIntrinsics::kinect_vga(), o);
  ASSERT_TRUE(r.ok());
  const std::string path = ::testing::TempDir() + "cpatch_sim_roundtrip.pcd";
  const PcdWriteResult w = write_pcd(path, r.cloud);
  ASSERT_TRUE(w.ok()) << w.message;
  const PcdReadResult back = read_pcd(path);
  ASSERT_TRUE(back.ok()) << back.message;
  ASSERT_EQ(back.cloud.width, 640);
  ASSERT_EQ(back.cloud.height, 480);
  ASSERT_TRUE(back.cloud.has_labels());
  ASSERT_TRUE(back.cloud.has_colors());
  std::size_t nan = 0;
  for (std::size_t i = 0; i < r.cloud.size(); ++i) {
    const bool finite = r.cloud.points[i].allFinite();
    ASSERT_EQ(back.cloud.points[i].allFinite(), finite) << i;
    if (finite) {
      ASSERT_EQ(back.cloud.points[i], r.cloud.points[i]) << i;  // binary PCD: floats bit for bit
    } else {
      ++nan;
    }
    ASSERT_EQ(back.cloud.labels[i], r.cloud.labels[i]) << i;
    ASSERT_EQ(back.cloud.colors[i], r.cloud.colors[i]) << i;
  }
  EXPECT_GT(nan, 1000u);  // harsh noise drops pixels
  std::remove(path.c_str());
}

}  // namespace
}  // namespace cpatch::sim
