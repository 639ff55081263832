#pragma once
// Shared by the robot tests (one definition per name, for unity builds).

#include "cpatch/core/rigid_transform.hpp"

namespace cpatch::test {

/// A pure translation.
inline RigidTransformd at(double x, double y, double z) { return {Mat3d::Identity(), Vec3d(x, y, z)}; }

}  // namespace cpatch::test
