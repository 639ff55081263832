// The range-sensor error models: each one's standard deviations along and
// across the viewing ray against its definition, the disparity model against
// a Monte Carlo propagation of pixel and disparity noise, and validation.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>
#include <string>

#include "cpatch/sensor/range_error_model.hpp"

namespace cpatch {
namespace {

/// Standard deviation of the covariance along the unit direction d.
double sigma_along(const Mat3<double>& C, const Vec3<double>& d) { return std::sqrt(d.dot(C * d)); }

void expect_symmetric_positive_definite(const Mat3<double>& C) {
  EXPECT_LT((C - C.transpose()).norm(), 1e-15 * C.norm());
  Eigen::SelfAdjointEigenSolver<Mat3<double>> eig(C);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
}

const Vec3<double> kPoints[] = {{0.0, 0.0, 1.0}, {0.3, -0.2, 0.8}, {-0.9, 0.6, 2.5}, {0.1, 0.1, 4.0}};

TEST(ConstantRangeError, AxialAndLateralSigmaAlongTheRay) {
  const ConstantRangeError m{0.003, 0.001};
  for (const auto& p : kPoints) {
    const Mat3<double> C = m.covariance(p);
    const Vec3<double> r = p.normalized();
    const Vec3<double> across = r.unitOrthogonal();
    EXPECT_NEAR(sigma_along(C, r), 0.003, 1e-12);
    EXPECT_NEAR(sigma_along(C, across), 0.001 * p.norm(), 1e-12);
    EXPECT_NEAR(sigma_along(C, r.cross(across)), 0.001 * p.norm(), 1e-12);
    expect_symmetric_positive_definite(C);
  }
}

TEST(LinearRangeError, AxialSigmaGrowsLinearly) {
  const LinearRangeError m{0.004, 0.0005};
  for (const auto& p : kPoints) {
    const Mat3<double> C = m.covariance(p);
    EXPECT_NEAR(sigma_along(C, p.normalized()), 0.004 * p.norm(), 1e-12);
    EXPECT_NEAR(sigma_along(C, p.normalized().unitOrthogonal()), 0.0005 * p.norm(), 1e-12);
  }
}

TEST(QuadraticRangeError, AxialSigmaGrowsWithRangeSquared) {
  const QuadraticRangeError m{0.0028, 0.0006};
  for (const auto& p : kPoints) {
    const double r = p.norm();
    EXPECT_NEAR(sigma_along(m.covariance(p), p.normalized()), 0.0028 * r * r, 1e-12);
  }
}

TEST(DisparityRangeError, KinectDefaultsGiveFourMillimetresAtOneMetre) {
  const auto m = DisparityRangeError::kinect();
  const Mat3<double> C = m.covariance(Vec3<double>(0, 0, 1));
  // sqrt(0.03) / (580 * 0.075) = 3.98 mm.
  EXPECT_NEAR(std::sqrt(C(2, 2)), 0.00398, 0.00001);
  EXPECT_NEAR(m.depth_sigma(1.0), std::sqrt(C(2, 2)), 1e-12);
  // On the optical axis the lateral deviation is sqrt(p) z / f.
  EXPECT_NEAR(std::sqrt(C(0, 0)), std::sqrt(0.12) / 580.0, 1e-12);
}

TEST(DisparityRangeError, DepthSigmaGrowsWithDepthSquared) {
  const auto m = DisparityRangeError::kinect();
  for (double z : {0.5, 1.0, 2.0, 3.0, 4.5}) {
    const Mat3<double> C = m.covariance(Vec3<double>(0.2 * z, -0.1 * z, z));
    EXPECT_NEAR(std::sqrt(C(2, 2)) / (z * z), m.depth_sigma(1.0), 1e-12) << "z = " << z;
    expect_symmetric_positive_definite(C);
  }
}

// The written-out entries against the Jacobian product they expand, and
// exactly symmetric (the fit's gathering and the bit-identity of batch
// fits rely on every copy computing the same bits).
TEST(DisparityRangeError, EntriesAreTheJacobianProductExactlySymmetric) {
  const DisparityRangeError m{525.0, 0.1, 0.2, 0.05};
  for (const auto& p : kPoints) {
    const Mat3<double> C = m.covariance(p);
    const double z = p.z(), t = -z * z / (525.0 * 0.1);
    Mat3<double> J;
    J << z / 525.0, 0, p.x() / z * t, 0, z / 525.0, p.y() / z * t, 0, 0, t;
    const Mat3<double> expected = J * Vec3<double>(0.2, 0.2, 0.05).asDiagonal() * J.transpose();
    EXPECT_LE((C - expected).norm(), 1e-15 * expected.norm());
    EXPECT_EQ(C, C.transpose());
  }
}

// First-order propagation against the sample covariance of back-projected
// (u, v, d) noise. At 1.5 m the disparity is ~29 px and its deviation 0.17 px,
// so the second-order terms are below 1 % of the deviations.
TEST(DisparityRangeError, MatchesMonteCarloPropagation) {
  const auto m = DisparityRangeError::kinect();
  const Vec3<double> p(0.4, -0.3, 1.5);
  const double f = m.focal_length_px, b = m.baseline_m;
  const double u = f * p.x() / p.z(), v = f * p.y() / p.z(), d = f * b / p.z();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> pix(0.0, std::sqrt(m.pixel_variance_px2)), disp(0.0, std::sqrt(m.disparity_variance_px2));
  const int n = 200000;
  Vec3<double> mean = Vec3<double>::Zero();
  Mat3<double> second = Mat3<double>::Zero();
  for (int i = 0; i < n; ++i) {
    const double di = d + disp(rng);
    const double z = f * b / di;
    const Vec3<double> q((u + pix(rng)) * z / f, (v + pix(rng)) * z / f, z);
    mean += q;
    second += q * q.transpose();
  }
  mean /= n;
  const Mat3<double> sample = second / n - mean * mean.transpose();
  const Mat3<double> C = m.covariance(p);
  // Sampling error of a variance with 2e5 samples is ~0.3 %; allow 3 %.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(sample(i, i) / C(i, i), 1.0, 0.03) << "diagonal " << i;
  }
  // The x-z correlation comes from the shared depth: check it too.
  const double corr = C(0, 2) / std::sqrt(C(0, 0) * C(2, 2));
  const double sample_corr = sample(0, 2) / std::sqrt(sample(0, 0) * sample(2, 2));
  EXPECT_NEAR(sample_corr, corr, 0.02);
}

TEST(SensorModel, VariantVisitsTheModel) {
  const SensorModel model = QuadraticRangeError{0.002, 0.0};
  const Vec3<double> p(0, 0, 2);
  EXPECT_NEAR(std::sqrt(covariance(model, p)(2, 2)), 0.008, 1e-12);
  const Mat3<float> Cf = covariance<float>(model, p.cast<float>());
  EXPECT_NEAR(std::sqrt(Cf(2, 2)), 0.008f, 1e-6f);
  EXPECT_TRUE(validate(model));
}

TEST(SensorModel, ValidateNamesTheFieldTheValueAndTheExpectation) {
  std::string why;
  EXPECT_FALSE((ConstantRangeError{-1.0, 0.0}).validate(&why));
  EXPECT_NE(why.find("sigma"), std::string::npos) << why;
  EXPECT_NE(why.find("-1"), std::string::npos) << why;
  EXPECT_NE(why.find("> 0"), std::string::npos) << why;

  EXPECT_FALSE((LinearRangeError{0.003, -0.1}).validate(&why));
  EXPECT_NE(why.find("lateral_per_metre"), std::string::npos) << why;

  EXPECT_FALSE((QuadraticRangeError{std::nan(""), 0.0}).validate(&why));
  EXPECT_NE(why.find("sigma_per_metre2"), std::string::npos) << why;

  DisparityRangeError d;
  d.baseline_m = 0.0;
  EXPECT_FALSE(d.validate(&why));
  EXPECT_NE(why.find("baseline_m"), std::string::npos) << why;
  d = {};
  d.disparity_variance_px2 = 0.0;  // zero disparity noise would give infinite weights
  EXPECT_FALSE(validate(SensorModel{d}, &why));
  EXPECT_NE(why.find("disparity_variance_px2"), std::string::npos) << why;
  d = {};
  d.focal_length_px = INFINITY;
  EXPECT_FALSE(d.validate(&why));
  EXPECT_TRUE(DisparityRangeError::kinect().validate(&why));
}

}  // namespace
}  // namespace cpatch
