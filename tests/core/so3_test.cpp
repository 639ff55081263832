#include "cpatch/core/so3.hpp"

#include <random>

#include <Eigen/LU>

#include <gtest/gtest.h>

namespace cpatch {
namespace {

template <typename S>
class So3Test : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(So3Test, Scalars);

TYPED_TEST(So3Test, ExpIsARotation) {
  using S = TypeParam;
  std::mt19937 rng(7);
  std::uniform_real_distribution<S> u(S(-3), S(3));
  for (int i = 0; i < 200; ++i) {
    const Vec3<S> r(u(rng), u(rng), u(rng));
    const Mat3<S> R = so3_exp(r);
    // Orthonormality to a few ulps of the scalar (x10 for the products).
    EXPECT_LT((R.transpose() * R - Mat3<S>::Identity()).cwiseAbs().maxCoeff(), S(20) * Eigen::NumTraits<S>::epsilon());
    EXPECT_NEAR(R.determinant(), S(1), S(20) * Eigen::NumTraits<S>::epsilon());
  }
}

TYPED_TEST(So3Test, LogInvertsExpOverTheWholeBall) {
  using S = TypeParam;
  std::mt19937 rng(11);
  std::normal_distribution<S> g;
  // Angles from 0 up to just under pi, including the tiny-angle series branch.
  for (const S angle : {S(0), S(1e-9), S(1e-4), S(0.1), S(1), S(2.5), S(3.0), S(3.14)}) {
    for (int i = 0; i < 20; ++i) {
      const Vec3<S> axis = Vec3<S>(g(rng), g(rng), g(rng)).normalized();
      const Vec3<S> r = angle * axis;
      const Vec3<S> back = so3_log(so3_exp(r));
      // float near pi loses precision in the axis: sqrt(eps) there.
      const S tol = angle > S(3) ? S(50) * std::sqrt(Eigen::NumTraits<S>::epsilon()) : S(50) * Eigen::NumTraits<S>::epsilon();
      EXPECT_LT((back - r).norm(), tol) << "angle " << angle;
    }
  }
}

TYPED_TEST(So3Test, WrapKeepsTheRotation) {
  using S = TypeParam;
  const Vec3<S> r = Vec3<S>(S(1), S(2), S(-2)).normalized() * S(5);  // |r| = 5 > pi
  const Vec3<S> w = wrap_rotation_vector(r);
  EXPECT_LE(w.norm(), kPi<S> + S(1e-6));
  EXPECT_LT((so3_exp(w) - so3_exp(r)).cwiseAbs().maxCoeff(), S(1e-5));
}

}  // namespace
}  // namespace cpatch
