#pragma once
// Shared by the sim tests (one definition per name, for unity builds).

#include "cpatch/core/rigid_transform.hpp"
#include "cpatch/sensor/pinhole_intrinsics.hpp"
#include "cpatch/sim/renderer.hpp"

namespace cpatch::sim::test {

inline const RigidTransformd kIdentity{};
inline const PinholeIntrinsics kK = PinholeIntrinsics::kinect_vga();

/// Render options without any sensor noise (exact ray-cast depths).
inline RenderOptions noiseless() {
  RenderOptions o;
  o.noise.reset();
  return o;
}

}  // namespace cpatch::sim::test
