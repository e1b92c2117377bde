// Small helpers shared by the kinematics implementations: index conversion, joint-range checks,
// choosing the 2π representative of an angle, finiteness tests (pure logic, header only).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

#include "kinematics/kinematics.hpp"

namespace sonoservo::fw::kin {

inline constexpr int kMaxJointsI = static_cast<int>(kMaxJoints);
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
/// Slack when testing a value against a joint range [rad or mm]: an analytic solution that lands
/// on a limit to within rounding counts as inside (and is clamped onto it).
inline constexpr double kLimitSlack = 1e-9;

/// Eigen index of joint i.
constexpr Eigen::Index ix(std::size_t i) {
  return static_cast<Eigen::Index>(i);
}

inline bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

inline double clamp_to(const JointRange& r, double v) {
  return std::clamp(v, r.min, r.max);
}

inline bool within(const JointRange& r, double v) {
  return v >= r.min - kLimitSlack && v <= r.max + kLimitSlack;
}

/// The representative θ + 2πk of `angle_rad` nearest to `seed_rad` that lies in `range`; false
/// when no representative lies in it. On success `out_rad` is clamped into the range.
inline bool wrap_into_range(double angle_rad, double seed_rad, const JointRange& range,
                            double& out_rad) {
  double a = angle_rad + kTwoPi * std::round((seed_rad - angle_rad) / kTwoPi);
  if (a > range.max + kLimitSlack) {
    a -= kTwoPi * std::ceil((a - range.max - kLimitSlack) / kTwoPi);
  } else if (a < range.min - kLimitSlack) {
    a += kTwoPi * std::ceil((range.min - kLimitSlack - a) / kTwoPi);
  }
  if (!within(range, a)) return false;
  out_rad = clamp_to(range, a);
  return true;
}

}  // namespace sonoservo::fw::kin
