#pragma once
/// \file
/// Options, status and result of solve_ik (inverse_kinematics.hpp, which
/// documents the algorithm and what each option does in it).

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>

#include "cpatch/robot/joint.hpp"

namespace cpatch {

struct IkOptions {
  double position_tolerance = 1e-4;       ///< [m] converged when |p* - p| <= this ...
  double orientation_tolerance = 1e-3;    ///< [rad] ... and the rotation angle to R* <= this
  int max_iterations = 100;               ///< steps per attempt
  int max_attempts = 6;                   ///< the seed, then deterministic restarts
  double orientation_weight = 0.3;        ///< [m/rad] scale of rotation errors in the step
  double min_damping = 1e-3;              ///< [m] lambda floor
  double error_damping_gain = 1.0;        ///< [-] weight of |e|^2 / 2 in lambda^2 (0: plain DLS)
  double singular_value_threshold = 0.04; ///< [m] eps: sigma_min below which damping grows
  double max_singular_damping = 0.08;     ///< [m] extra lambda at sigma_min = 0
  double max_step = 0.35;                 ///< [rad or m] largest joint change per iteration
  double limit_avoidance_gain = 0.1;      ///< [-] k in [0, 1]; 0 disables the null-space term
  int stall_iterations = 8;               ///< iterations without progress that end an attempt
  int repeated_minimum_attempts = 4;      ///< stop restarting once this many attempts stall at one residual (0: never)
  std::uint64_t restart_seed = 1;         ///< seeds the restart configurations

  bool validate(std::string* why = nullptr) const;
};

enum class IkStatus {
  kConverged,      ///< within both tolerances and the joint limits
  kNotReachable,   ///< beyond the reach bound, or every attempt stalled away from the target
  kJointLimit,     ///< the best attempt stalled with joints held at their limits
  kMaxIterations,  ///< the best attempt was still improving when its iterations ran out
  kInvalidOptions, ///< IkOptions::validate failed (message names the field)
  kInvalidInput,   ///< non-finite or improper target, or a seed of the wrong size / non-finite
};

inline const char* to_string(IkStatus s) {
  switch (s) {
    case IkStatus::kConverged: return "converged";
    case IkStatus::kNotReachable: return "not reachable";
    case IkStatus::kJointLimit: return "joint limit";
    case IkStatus::kMaxIterations: return "max iterations";
    case IkStatus::kInvalidOptions: return "invalid options";
    case IkStatus::kInvalidInput: return "invalid input";
  }
  return "unknown";
}

struct IkResult {
  IkStatus status = IkStatus::kInvalidInput;
  std::string message;  ///< one line on failure; empty when converged
  JointVector q;        ///< the best configuration found (within limits); empty on invalid input
  double position_error = std::numeric_limits<double>::infinity();     ///< [m] at q
  double orientation_error = std::numeric_limits<double>::infinity();  ///< [rad] at q
  int iterations = 0;   ///< steps over all attempts
  int attempts = 0;     ///< attempts started
  bool ok() const { return status == IkStatus::kConverged; }
};

namespace detail {

inline bool ik_fail(std::string* why, const char* field, double value, const char* expected) {
  if (why) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "IkOptions.%s = %g, expected %s", field, value, expected);
    *why = buf;
  }
  return false;
}

}  // namespace detail

inline bool IkOptions::validate(std::string* why) const {
  using detail::ik_fail;
  const auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!pos(position_tolerance)) return ik_fail(why, "position_tolerance", position_tolerance, "> 0");
  if (!pos(orientation_tolerance)) return ik_fail(why, "orientation_tolerance", orientation_tolerance, "> 0");
  if (max_iterations < 1) return ik_fail(why, "max_iterations", max_iterations, ">= 1");
  if (max_attempts < 1) return ik_fail(why, "max_attempts", max_attempts, ">= 1");
  if (!pos(orientation_weight)) return ik_fail(why, "orientation_weight", orientation_weight, "> 0");
  if (!pos(min_damping)) return ik_fail(why, "min_damping", min_damping, "> 0");
  if (!nonneg(error_damping_gain)) return ik_fail(why, "error_damping_gain", error_damping_gain, ">= 0");
  if (!nonneg(singular_value_threshold))
    return ik_fail(why, "singular_value_threshold", singular_value_threshold, ">= 0");
  if (!nonneg(max_singular_damping)) return ik_fail(why, "max_singular_damping", max_singular_damping, ">= 0");
  if (!pos(max_step)) return ik_fail(why, "max_step", max_step, "> 0");
  if (!(nonneg(limit_avoidance_gain) && limit_avoidance_gain <= 1.0))
    return ik_fail(why, "limit_avoidance_gain", limit_avoidance_gain, "in [0, 1]");
  if (stall_iterations < 1) return ik_fail(why, "stall_iterations", stall_iterations, ">= 1");
  if (repeated_minimum_attempts < 0)
    return ik_fail(why, "repeated_minimum_attempts", repeated_minimum_attempts, ">= 0");
  return true;
}

}  // namespace cpatch

