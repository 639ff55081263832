#pragma once
/// \file
/// Least-squares refinement of the RANSAC winners: geometric (orthogonal
/// distance) residuals, sensor-noise weighting and a Huber loss, minimised
/// by a fixed-size Levenberg-Marquardt (no allocation inside the loop).
///
/// - torus (valve rings): centre, axis, ring radius R and tube radius a, the
///   residual |p - nearest point of the centre circle| - a. A circle fitted
///   to the visible front of a ring tube sits about a tube radius toward the
///   sensor and underestimates nothing else; the torus removes that bias,
///   so the centre is the centre of the ring tube's centre circle;
/// - 3D circle (a = 0), sphere, cylinder; planes by PCA.
///
/// Weighting: each residual is divided by its standard deviation under the
/// sensor model sigma^2 = sigma_l^2 + (sigma_a^2 - sigma_l^2) (g . ray)^2,
/// where g is the residual's gradient with respect to the point, ray the
/// viewing direction, sigma_a = axial_sigma_per_m2 z^2 (Kinect-class depth
/// noise) and sigma_l = lateral_sigma_per_m z (pixel footprint): the
/// first-order propagation of a ray-aligned point covariance.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <vector>

#include <Eigen/Cholesky>

#include "cpatch/cloud/point_moments.hpp"
#include "cpatch/core/span.hpp"
#include "cpatch/core/types.hpp"
#include "cpatch/detect/detail/point_lanes.hpp"
#include "cpatch/detect/detail/tube_lanes.hpp"
#include "cpatch/detect/shapes.hpp"
#include "cpatch/fit/fit_options.hpp"  // RobustLoss, shared with the patch fit

namespace cpatch {

struct RefinementOptions {
  int max_iterations = 20;            ///< LM iterations (>= 1)
  RobustLoss loss = RobustLoss::kHuber;  ///< Cauchy ignores gross outliers (mixed and flying pixels) but needs a good start
  double huber_sigmas = 2.0;          ///< the loss's scale in standard deviations (> 0)
  double axial_sigma_per_m2 = 0.004;  ///< depth noise sigma_a = this * z^2 [1/m] (> 0)
  double lateral_sigma_per_m = 0.0006;  ///< lateral noise sigma_l = this * z [m/m] (> 0)
  double relative_tolerance = 1e-6;   ///< stop when the cost decreases by less than this fraction
  /// Torus fits see only the tube's half facing the sensor (a range image):
  /// a point farther from the sensor than the centre circle is measured to
  /// the front surface, residual -(s + a), not to the back one. With depth
  /// noise near the tube radius (Kinect beyond 2 m) the closed torus folds
  /// the far noise back onto the surface and pulls the centre 1-2 cm
  /// toward the sensor.
  bool visible_tube_half = false;

  bool validate(std::string* why = nullptr) const {
    auto fail = [&](const std::string& m) {
      if (why) *why = "RefinementOptions." + m;
      return false;
    };
    if (max_iterations < 1) return fail("max_iterations = " + std::to_string(max_iterations) + ", expected >= 1");
    if (!(huber_sigmas > 0)) return fail("huber_sigmas = " + std::to_string(huber_sigmas) + ", expected > 0");
    if (!(axial_sigma_per_m2 > 0)) return fail("axial_sigma_per_m2 = " + std::to_string(axial_sigma_per_m2) + ", expected > 0");
    if (!(lateral_sigma_per_m > 0)) return fail("lateral_sigma_per_m = " + std::to_string(lateral_sigma_per_m) + ", expected > 0");
    if (!(relative_tolerance >= 0))
      return fail("relative_tolerance = " + std::to_string(relative_tolerance) + ", expected >= 0");
    return true;
  }

  /// One point's noise in the form the weighting reads: the variance of a
  /// residual with unit point gradient g is lateral + excess (g . ray)^2.
  /// It depends on the point alone, so a fit computes it once per point,
  /// not at every evaluation.
  struct PointNoise {
    Vec3d ray = Vec3d::Zero();  ///< unit viewing direction (zero at the sensor origin)
    double lateral = 0;         ///< sigma_l^2
    double excess = 0;          ///< sigma_a^2 - sigma_l^2
    double variance(const Vec3d& g) const {
      const double c = g.dot(ray);
      return lateral + excess * c * c;
    }
  };

  PointNoise noise(const Vec3d& p) const {
    const double z = std::max(p.z(), 1e-3), range = p.norm();
    const double sa = axial_sigma_per_m2 * z * z, sl = lateral_sigma_per_m * z;
    PointNoise n;
    if (range > 0) n.ray = p / range;
    n.lateral = sl * sl;
    n.excess = sa * sa - sl * sl;
    return n;
  }

  /// Variance of a residual with point gradient g (unit) at point p.
  /// noise(p).variance(g) without forming the unit ray: (g . p)^2 / |p|^2
  /// for (g . ray)^2 saves a square root and three divisions, which count
  /// in the ring tests (ring_statistics: 15 % of Method I's clustering and
  /// ring search time on plant walls).
  double variance(const Vec3d& p, const Vec3d& g) const { return variance(p.x(), p.y(), p.z(), g.x(), g.y(), g.z()); }

  /// variance(p, g) on the coordinates of p and g: T is double, or an
  /// Eigen array for several points at once (ring_statistics: detail::PointLane).
  /// No branch: at p = 0, g . p = 0 and the ray's term is 0.
  template <typename T>
  T variance(const T& px, const T& py, const T& pz, const T& gx, const T& gy, const T& gz) const {
    using S = typename detail::LaneScalar<T>::type;
    const T z = detail::lane_max(pz, S(1e-3)), range2 = (px * px + py * py) + pz * pz;  // Vec3d's order: (x + y) + z
    const T sa = S(axial_sigma_per_m2) * z * z, sl = S(lateral_sigma_per_m) * z;
    const T gp = (gx * px + gy * py) + gz * pz;
    const T c2 = gp * gp / detail::lane_max(range2, detail::lane_tiny<T>());
    return sl * sl + (sa * sa - sl * sl) * c2;
  }
};

struct RefinementReport {
  bool converged = false;
  int iterations = 0;
  double rms = 0;  ///< RMS of the unweighted geometric residuals [m]
};

namespace detail {

/// The sector of atan2(y, x) among 4 x PerQuadrant equal sectors counted
/// from -180 degrees, floor((atan2(y, x) + pi) / width), from comparisons
/// with the tangents of the sector boundaries: no division and no
/// polynomial, and the same partition as the angle (quadrant boundaries
/// are sector boundaries). PerQuadrant is 3 (30 degree sectors) or 9 (10
/// degrees). std::atan2 was a tenth of Method I's time (ring_statistics,
/// lateral_tube_radius); a polynomial atan2 with its division cost about
/// 0.2 ms a plant-wall frame more than these comparisons.
template <int PerQuadrant>
inline int angle_sector(double y, double x) {
  static_assert(PerQuadrant == 3 || PerQuadrant == 9, "sectors of 30 or 10 degrees");
  // tan(10 k degrees), k = 1..8; the 30 degree sectors use k = 3 and 6.
  constexpr double kTan10[8] = {0.17632698070846498, 0.36397023426620234, 0.57735026918962573, 0.83909963117728001,
                                1.19175359259421, 1.7320508075688767, 2.7474774194546216, 5.6712818196177066};
  constexpr int kStep = 9 / PerQuadrant;
  const double ax = std::abs(x), ay = std::abs(y);
  int within = 0;  // sectors of the quadrant below the angle from the x axis
  for (int k = kStep - 1; k < 8; k += kStep) within += ay > kTan10[k] * ax ? 1 : 0;
  // Quadrants from -180 degrees: (x < 0, y < 0), (x >= 0, y < 0), (x >= 0, y >= 0), (x < 0, y >= 0);
  // the second and fourth count their sectors from the y axis.
  if (y < 0) return x < 0 ? within : 2 * PerQuadrant - 1 - within;
  return x < 0 ? 4 * PerQuadrant - 1 - within : 2 * PerQuadrant + within;
}

/// Two unit vectors completing n to an orthonormal basis.
inline void tangent_basis(const Vec3d& n, Vec3d* t1, Vec3d* t2) {
  const Vec3d h = std::abs(n.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
  *t1 = n.cross(h).normalized();
  *t2 = n.cross(*t1);
}

/// IRLS weight and cost of a standardised residual u under the loss with scale k.
inline double loss_weight(RobustLoss loss, double u, double k) {
  if (loss == RobustLoss::kNone) return 1.0;
  if (loss == RobustLoss::kCauchy) return 1.0 / (1.0 + (u / k) * (u / k));
  return std::abs(u) <= k ? 1.0 : k / std::abs(u);
}
inline double loss_cost(RobustLoss loss, double u, double k) {
  if (loss == RobustLoss::kNone) return 0.5 * u * u;
  if (loss == RobustLoss::kCauchy) return 0.5 * k * k * std::log1p((u / k) * (u / k));
  const double a = std::abs(u);
  return a <= k ? 0.5 * u * u : k * (a - 0.5 * k);
}

/// Per-thread scratch for the points' noise: no allocation once a thread
/// has fitted its largest point set.
inline std::vector<RefinementOptions::PointNoise>& point_noise_scratch() {
  thread_local std::vector<RefinementOptions::PointNoise> scratch;
  return scratch;
}

/// Two doubles in one SSE2 register: the torus evaluates two points at
/// once, lane j point i + j. The lanes never mix, so one point alone is
/// the same computation with both lanes holding it.
using Lane2 = Eigen::Array2d;

/// Per lane, a < b ? then : otherwise, in packets. Eigen 3.4's select()
/// goes lane by lane and writes each lane through memory, and the packet
/// read back after it stalls: that stall was a third of the torus
/// residual's time.
inline Lane2 select_lt(const Lane2& a, const Lane2& b, const Lane2& then, const Lane2& otherwise) {
  namespace ei = Eigen::internal;
  // The packet Eigen itself gives a two-double array: two doubles where
  // the target has them, else one (packet_traits' `half` is four doubles
  // under AVX-512).
  using Packet = ei::find_best_packet<double, 2>::type;
  constexpr int kStep = ei::unpacket_traits<Packet>::size;
  static_assert(2 % kStep == 0, "a Lane2 holds whole packets");
  Lane2 out;
  for (int i = 0; i < 2; i += kStep) {
    const Packet mask = ei::pcmp_lt(ei::ploadu<Packet>(a.data() + i), ei::ploadu<Packet>(b.data() + i));
    ei::pstoreu(out.data() + i,
                ei::pselect(mask, ei::ploadu<Packet>(then.data() + i), ei::ploadu<Packet>(otherwise.data() + i)));
  }
  return out;
}

/// Torus or circle (a = 0) residual of two points (lane j: point j):
/// returns the residuals and fills their point gradients g and, with
/// kJacobian, their Jacobian rows over (c, n tilt t1 t2, R [, a]). A trial
/// step's cost needs no Jacobian, and most trials of these fits are rejected.
template <int N, bool kJacobian = true>
Lane2 torus_residual2(const Lane2 (&p)[3], const Vec3d& c, const Vec3d& n, const Vec3d& t1, const Vec3d& t2, double R,
                      double a, Lane2 (&J)[N], Lane2 (&g)[3], bool visible_half) {
  const Lane2 dx = p[0] - c.x(), dy = p[1] - c.y(), dz = p[2] - c.z();
  const Lane2 h = (n.x() * dx + n.y() * dy) + n.z() * dz;  // Vec3d::dot's order
  const Lane2 qx = dx - h * n.x(), qy = dy - h * n.y(), qz = dz - h * n.z();
  const Lane2 rho = ((qx * qx + qy * qy) + qz * qz).sqrt().max(1e-12);
  const Lane2 e = rho - R;
  const Lane2 s = (h * h + e * e).sqrt().max(1e-12);
  // Two reciprocals for the six quotients below: a division takes as long
  // as several multiplications.
  const Lane2 inv_rho = rho.inverse(), inv_s = s.inverse();
  const Lane2 er = e * inv_rho;
  g[0] = (h * n.x() + er * qx) * inv_s;
  g[1] = (h * n.y() + er * qy) * inv_s;
  g[2] = (h * n.z() + er * qz) * inv_s;
  // Beyond the centre circle as seen from the sensor: signed distance -s.
  Lane2 sign = Lane2::Ones();
  if (visible_half) sign = select_lt(Lane2::Zero(), (g[0] * p[0] + g[1] * p[1]) + g[2] * p[2], -sign, sign);
  if constexpr (kJacobian) {
    const Lane2 tilt = sign * h * R * (inv_rho * inv_s);
    J[0] = -sign * g[0];
    J[1] = -sign * g[1];
    J[2] = -sign * g[2];
    J[3] = tilt * ((dx * t1.x() + dy * t1.y()) + dz * t1.z());
    J[4] = tilt * ((dx * t2.x() + dy * t2.y()) + dz * t2.z());
    J[5] = -sign * e * inv_s;
    if constexpr (N == 7) J[6] = Lane2::Constant(-1.0);
  }
  for (Lane2& gk : g) gk *= sign;
  return sign * s - a;
}

/// Huber's or no loss on two standardised residuals u at once: their
/// costs and, with w, their IRLS weights, the same values as loss_cost and
/// loss_weight. Cauchy's goes lane by lane.
inline Lane2 loss_cost2(RobustLoss loss, const Lane2& u, double k, Lane2* w) {
  if (loss == RobustLoss::kCauchy) {
    if (w) *w = Lane2(loss_weight(loss, u[0], k), loss_weight(loss, u[1], k));
    return Lane2(loss_cost(loss, u[0], k), loss_cost(loss, u[1], k));
  }
  if (loss == RobustLoss::kNone) {
    if (w) w->setOnes();
    return 0.5 * u * u;
  }
  const Lane2 a = u.abs(), kk = Lane2::Constant(k);  // outside the quadratic part where k < |u|
  if (w) *w = select_lt(kk, a, k / a, Lane2::Ones());
  return select_lt(kk, a, k * (a - 0.5 * k), 0.5 * u * u);
}

/// Problems that evaluate two points at once (`eval2`, and `residual2`
/// without the Jacobian) take the two-lane path of levenberg_marquardt.
template <typename Problem, typename = void>
struct HasEval2 : std::false_type {};
template <typename Problem>
struct HasEval2<Problem, std::void_t<decltype(&Problem::eval2)>> : std::true_type {};

/// Levenberg-Marquardt over a problem with a fixed parameter count N:
/// `eval(i, &J, &g)` returns residual i with its Jacobian row and point
/// gradient, `point(i)` the point, `apply(delta)` updates the state.
template <int N, typename Problem>
RefinementReport levenberg_marquardt(Problem* prob, std::size_t count, const RefinementOptions& o) {
  using VecN = Eigen::Matrix<double, N, 1>;
  using MatN = Eigen::Matrix<double, N, N>;
  RefinementReport rep;
  std::vector<RefinementOptions::PointNoise>& noise = point_noise_scratch();
  noise.resize(count);
  for (std::size_t i = 0; i < count; ++i) noise[i] = o.noise(prob->point(i));
  auto cost_of = [&](const Problem& pr, MatN* jtj, VecN* jtr) {
    double cost = 0;
    if (jtj) jtj->setZero(), jtr->setZero();
    std::size_t i = 0;
    if constexpr (HasEval2<Problem>::value) {
      // Two points per step; each lane accumulates its own sums (the
      // upper triangle, as below), added together at the end.
      Lane2 acc[N * (N + 1) / 2], accr[N];
      for (Lane2& v : acc) v.setZero();
      for (Lane2& v : accr) v.setZero();
      for (; i + 1 < count; i += 2) {
        Lane2 J2[N], g2[3];
        const Lane2 r = jtj ? pr.eval2(i, J2, g2) : pr.residual2(i, g2);
        const RefinementOptions::PointNoise &n0 = noise[i], &n1 = noise[i + 1];
        const Lane2 c = (g2[0] * Lane2(n0.ray.x(), n1.ray.x()) + g2[1] * Lane2(n0.ray.y(), n1.ray.y())) +
                        g2[2] * Lane2(n0.ray.z(), n1.ray.z());
        const Lane2 var = Lane2(n0.lateral, n1.lateral) + Lane2(n0.excess, n1.excess) * c * c;
        const Lane2 inv_sigma = var.sqrt().inverse();
        const Lane2 u = r * inv_sigma;
        Lane2 loss_w;
        const Lane2 costs = loss_cost2(o.loss, u, o.huber_sigmas, jtj ? &loss_w : nullptr);
        cost += costs[0];
        cost += costs[1];
        if (!jtj) continue;
        const Lane2 w = loss_w * (inv_sigma * inv_sigma);
        Lane2 wj[N];
        for (int row = 0; row < N; ++row) wj[row] = w * J2[row];
        int k = 0;
        for (int row = 0; row < N; ++row) {
          for (int col = row; col < N; ++col) acc[k++] += wj[row] * J2[col];
          accr[row] += r * wj[row];
        }
      }
      if (jtj) {
        int k = 0;
        for (int row = 0; row < N; ++row) {
          for (int col = row; col < N; ++col, ++k) (*jtj)(row, col) = acc[k][0] + acc[k][1];
          (*jtr)[row] = accr[row][0] + accr[row][1];
        }
      }
    }
    Eigen::Matrix<double, 1, N> J;
    Vec3d g;
    for (; i < count; ++i) {  // every point, or the last of an odd count
      const double r = pr.eval(i, &J, &g);
      // Through 1 / sigma, as the lanes above: the odd point's terms round
      // as they would in a lane.
      const double inv_sigma = 1.0 / std::sqrt(noise[i].variance(g));
      const double u = r * inv_sigma;
      cost += loss_cost(o.loss, u, o.huber_sigmas);
      if (jtj) {
        const double w = loss_weight(o.loss, u, o.huber_sigmas) * (inv_sigma * inv_sigma);
        // The upper triangle only, in fixed-size loops (mirrored below):
        // Eigen's selfadjoint rankUpdate takes a generic path for these
        // sizes and was a fifth of Method I's time.
        const Eigen::Matrix<double, N, 1> wj = w * J.transpose();
        for (int row = 0; row < N; ++row) {
          for (int col = row; col < N; ++col) (*jtj)(row, col) += wj[row] * J[col];
        }
        jtr->noalias() += r * wj;
      }
    }
    if (jtj) jtj->template triangularView<Eigen::StrictlyLower>() = jtj->transpose();
    return cost;
  };
  MatN jtj;
  VecN jtr;
  double cost = cost_of(*prob, &jtj, &jtr);
  double lambda = 1e-3;
  for (rep.iterations = 0; rep.iterations < o.max_iterations; ++rep.iterations) {
    MatN a = jtj;
    a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-12);
    const VecN delta = a.ldlt().solve(-jtr);
    if (!delta.allFinite()) break;
    // The decrease the quadratic model promises for this step. Under the
    // tolerance, a taken step would most likely end the loop as too small:
    // stop now, not after raising the damping tenfold per rejected trial
    // up to 1e8 (up to 17 trials from 1e-9). On plant walls this cut the
    // torus fits' mean iterations from 13.6 to 12.5 (free tube) and from
    // 10.9 to 9.2 (fixed tube), and changed no found or false count.
    const double predicted = -(jtr.dot(delta) + 0.5 * delta.dot(jtj * delta));
    if (predicted <= o.relative_tolerance * cost) {
      rep.converged = true;
      break;
    }
    Problem trial = *prob;
    trial.apply(delta);
    // The trial's cost alone: most trials of these fits are rejected, and
    // the normal equations are needed only where a step is taken. The
    // cost is the same sum either way, so the path is the same.
    const double trial_cost = cost_of(trial, nullptr, nullptr);
    if (trial_cost < cost) {
      const bool small = cost - trial_cost <= o.relative_tolerance * cost;
      *prob = trial;
      cost = trial_cost;
      lambda = std::max(lambda * 0.1, 1e-9);
      if (small) {
        rep.converged = true;
        break;
      }
      cost_of(*prob, &jtj, &jtr);
    } else {
      lambda *= 10;
      if (lambda > 1e8) {
        rep.converged = true;  // no descent direction left: at a minimum to working precision
        break;
      }
    }
  }
  double sum2 = 0;
  std::size_t i = 0;
  if constexpr (HasEval2<Problem>::value) {
    Lane2 g2[3];
    for (; i + 1 < count; i += 2) {
      const Lane2 r = prob->residual2(i, g2);
      sum2 += r[0] * r[0];
      sum2 += r[1] * r[1];
    }
  }
  Eigen::Matrix<double, 1, N> J;
  Vec3d g;
  for (; i < count; ++i) {
    const double r = prob->eval(i, &J, &g);
    sum2 += r * r;
  }
  rep.rms = count ? std::sqrt(sum2 / double(count)) : 0.0;
  return rep;
}

template <int N>
struct TorusProblem {
  Span<const Vec3f> pts;
  Vec3d c, n, t1, t2;
  double R, a;
  bool visible_half = false;
  Vec3d point(std::size_t i) const { return pts[i].cast<double>(); }
  double eval(std::size_t i, Eigen::Matrix<double, 1, N>* J, Vec3d* g) const {
    const Vec3f& q = pts[i];
    const Lane2 p[3] = {Lane2::Constant(q.x()), Lane2::Constant(q.y()), Lane2::Constant(q.z())};
    Lane2 J2[N], g2[3];
    const Lane2 r = torus_residual2<N>(p, c, n, t1, t2, R, a, J2, g2, visible_half);
    for (int k = 0; k < N; ++k) (*J)(k) = J2[k][0];
    *g = Vec3d(g2[0][0], g2[1][0], g2[2][0]);
    return r[0];
  }
  /// Points i and i + 1.
  Lane2 eval2(std::size_t i, Lane2 (&J)[N], Lane2 (&g)[3]) const {
    Lane2 p[3];
    load_pair(i, p);
    return torus_residual2<N>(p, c, n, t1, t2, R, a, J, g, visible_half);
  }
  /// eval2 without the Jacobian.
  Lane2 residual2(std::size_t i, Lane2 (&g)[3]) const {
    Lane2 p[3], unused[N];
    load_pair(i, p);
    return torus_residual2<N, false>(p, c, n, t1, t2, R, a, unused, g, visible_half);
  }
  void load_pair(std::size_t i, Lane2 (&p)[3]) const {
    const Vec3f &p0 = pts[i], &p1 = pts[i + 1];
    p[0] = Lane2(p0.x(), p1.x());
    p[1] = Lane2(p0.y(), p1.y());
    p[2] = Lane2(p0.z(), p1.z());
  }
  void apply(const Eigen::Matrix<double, N, 1>& d) {
    c += d.template head<3>();
    n = (n + d(3) * t1 + d(4) * t2).normalized();
    tangent_basis(n, &t1, &t2);
    R += d(5);
    if constexpr (N == 7) a += d(6);
  }
};

struct SphereProblem {
  Span<const Vec3f> pts;
  Vec3d c;
  double R;
  Vec3d point(std::size_t i) const { return pts[i].cast<double>(); }
  double eval(std::size_t i, Eigen::Matrix<double, 1, 4>* J, Vec3d* g) const {
    const Vec3d d = point(i) - c;
    const double r = std::max(d.norm(), 1e-12);
    *g = d / r;
    J->head<3>() = -g->transpose();
    (*J)(3) = -1.0;
    return r - R;
  }
  void apply(const Eigen::Matrix<double, 4, 1>& d) {
    c += d.head<3>();
    R += d(3);
  }
};

struct CylinderProblem {
  Span<const Vec3f> pts;
  Vec3d x0, u, t1, t2;
  double R;
  Vec3d point(std::size_t i) const { return pts[i].cast<double>(); }
  double eval(std::size_t i, Eigen::Matrix<double, 1, 5>* J, Vec3d* g) const {
    const Vec3d d = point(i) - x0;
    const double along = u.dot(d);
    const Vec3d q = d - along * u;
    const double rho = std::max(q.norm(), 1e-12);
    *g = q / rho;
    (*J)(0) = -g->dot(t1);
    (*J)(1) = -g->dot(t2);
    (*J)(2) = -along * g->dot(t1);
    (*J)(3) = -along * g->dot(t2);
    (*J)(4) = -1.0;
    return rho - R;
  }
  void apply(const Eigen::Matrix<double, 5, 1>& d) {
    x0 += d(0) * t1 + d(1) * t2;
    u = (u + d(2) * t1 + d(3) * t2).normalized();
    tangent_basis(u, &t1, &t2);
    R += d(4);
  }
};

}  // namespace detail

/// A ring: the torus whose tube centre circle is `circle`, tube radius `tube`.
struct RingFit {
  Circle3d circle{};       ///< centre circle of the tube
  double tube_radius = 0;  ///< [m]
  RefinementReport report;
};

/// Refines a torus from an initial centre circle and tube radius. The
/// returned normal keeps the initial normal's side.
inline RingFit refine_torus(Span<const Vec3f> points, const Circle3d& initial, double tube_radius,
                            const RefinementOptions& o = {}) {
  detail::TorusProblem<7> pr{points, initial.centre, initial.normal.normalized(), {}, {}, initial.radius, tube_radius,
                             o.visible_tube_half};
  detail::tangent_basis(pr.n, &pr.t1, &pr.t2);
  RingFit fit;
  fit.report = detail::levenberg_marquardt<7>(&pr, points.size(), o);
  fit.circle = {pr.c, pr.n, pr.R};
  fit.tube_radius = pr.a;
  return fit;
}

/// Refines a torus with the tube radius held at `tube_radius` (6 parameters).
inline RingFit refine_torus_fixed_tube(Span<const Vec3f> points, const Circle3d& initial, double tube_radius,
                                       const RefinementOptions& o = {}) {
  detail::TorusProblem<6> pr{points, initial.centre, initial.normal.normalized(), {}, {}, initial.radius, tube_radius,
                             o.visible_tube_half};
  detail::tangent_basis(pr.n, &pr.t1, &pr.t2);
  RingFit fit;
  fit.report = detail::levenberg_marquardt<6>(&pr, points.size(), o);
  fit.circle = {pr.c, pr.n, pr.R};
  fit.tube_radius = tube_radius;
  return fit;
}

/// The tube radius from the points' spread across the viewing ray: each
/// point's offset from the nearest point of the centre circle, along the
/// direction across both the ray and the ring, is uniform on [-a, a] for
/// the visible half of a tube (a tube's silhouette is 2 a wide from any
/// side), so a = sqrt(3) x its standard deviation. This uses the sensor's
/// precise lateral coordinates, not its noisy depth.
inline double lateral_tube_radius(Span<const Vec3f> points, const Circle3d& circle) {
  // Spread within 12 sectors around the ring, pooled: an error of the circle
  // shifts each sector's offsets by a constant, which must not count as spread.
  constexpr int kSectors = 12;
  double sum[kSectors] = {}, sum2[kSectors] = {}, count_in[kSectors] = {};
  Vec3d t1, t2;
  detail::tangent_basis(circle.normal, &t1, &t2);
  // A step of points at a time in float lanes (detail/tube_lanes.hpp: the
  // offsets are millimetres), then the sector sums in double and in point order.
  const Vec3f c = circle.centre.cast<float>(), n = circle.normal.cast<float>();
  const float radius = float(circle.radius);
  const bool wide = detail::avx2_point_lanes();
  const std::size_t count = points.size(), step = wide ? detail::kWideTubeLanes : detail::kPointLanes;
  for (std::size_t i = 0; i < count; i += step) {
    detail::TubeLaneValues v;
#if CPATCH_WIDE_KERNELS
    if (wide) detail::tube_lanes_avx2(points, count, i, c, n, radius, &v);
    else detail::tube_lanes_four(points, count, i, c, n, radius, &v);
#else
    detail::tube_lanes_four(points, count, i, c, n, radius, &v);
#endif
    for (std::size_t j = 0, lanes = std::min(step, count - i); j < lanes; ++j) {
      if (!(v.rho[j] > 0)) continue;
      if (!(v.across2[j] > 0.25f * v.range2[j])) continue;  // the tube runs within 30 deg of the ray here: no clean silhouette
      const double along_t1 = (v.qx[j] * t1.x() + v.qy[j] * t1.y()) + v.qz[j] * t1.z();
      const double along_t2 = (v.qx[j] * t2.x() + v.qy[j] * t2.y()) + v.qz[j] * t2.z();
      const int k = detail::angle_sector<kSectors / 4>(along_t2, along_t1);
      const double offset = v.e[j];
      sum[k] += offset;
      sum2[k] += offset * offset;
      count_in[k] += 1;
    }
  }
  double pooled = 0, dof = 0;
  for (int k = 0; k < kSectors; ++k) {
    if (count_in[k] < 2) continue;
    pooled += sum2[k] - sum[k] * sum[k] / count_in[k];
    dof += count_in[k] - 1;
  }
  return dof > 0 ? std::sqrt(3.0 * pooled / dof) : 0.0;
}

/// Refines a 3D circle (points on the curve itself).
inline Circle3d refine_circle(Span<const Vec3f> points, const Circle3d& initial, const RefinementOptions& o = {},
                              RefinementReport* report = nullptr) {
  detail::TorusProblem<6> pr{points, initial.centre, initial.normal.normalized(), {}, {}, initial.radius, 0.0};
  detail::tangent_basis(pr.n, &pr.t1, &pr.t2);
  const RefinementReport rep = detail::levenberg_marquardt<6>(&pr, points.size(), o);
  if (report) *report = rep;
  return {pr.c, pr.n, pr.R};
}

inline Sphere3d refine_sphere(Span<const Vec3f> points, const Sphere3d& initial, const RefinementOptions& o = {},
                              RefinementReport* report = nullptr) {
  detail::SphereProblem pr{points, initial.centre, initial.radius};
  const RefinementReport rep = detail::levenberg_marquardt<4>(&pr, points.size(), o);
  if (report) *report = rep;
  return {pr.c, pr.R};
}

inline Cylinder3d refine_cylinder(Span<const Vec3f> points, const Cylinder3d& initial, const RefinementOptions& o = {},
                                  RefinementReport* report = nullptr) {
  detail::CylinderProblem pr{points, initial.point, initial.axis.normalized(), {}, {}, initial.radius};
  detail::tangent_basis(pr.u, &pr.t1, &pr.t2);
  const RefinementReport rep = detail::levenberg_marquardt<5>(&pr, points.size(), o);
  if (report) *report = rep;
  return {pr.x0, pr.u, pr.R};
}

/// Least-squares plane (PCA); the normal keeps the side of `initial`.
/// Preconditions: points.size() >= 3.
inline Plane3d refine_plane(Span<const Vec3f> points, const Plane3d& initial) {
  PointMoments m;
  for (const Vec3f& p : points) m.add(p);
  const PrincipalAxes pa = principal_axes(m);
  Vec3d n = pa.normal();
  if (n.dot(initial.normal) < 0) n = -n;
  return {n, -n.dot(pa.centroid)};
}

}  // namespace cpatch
