#include "kinematics/phantom_premium.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "kinematics/joint_limits.hpp"

namespace sonoservo::fw {

using kin::ix;

namespace {

constexpr double kHalfPi = 0.5 * std::numbers::pi;
/// Below this distance [mm] the wrist counts as on the q1 axis, or at the shoulder.
constexpr double kAxisMm = 1e-9;

}  // namespace

PhantomPremium15Kinematics::PhantomPremium15Kinematics(const KinematicsConfig& config)
    : l1_mm_(config.l1_mm), l2_mm_(config.l2_mm), base_offset_mm_(config.base_offset_mm) {
  for (std::size_t i = 0; i < kJoints; ++i) range_[i] = config.range[i];
}

ToolPose PhantomPremium15Kinematics::forward(const JointVector& q) const {
  const double s1 = std::sin(q(0));
  const double c1 = std::cos(q(0));
  const double r = l1_mm_ * std::cos(q(1)) + l2_mm_ * std::sin(q(2));
  ToolPose pose;
  pose.position_mm =
      base_offset_mm_ +
      Eigen::Vector3d(s1 * r, l1_mm_ * std::sin(q(1)) - l2_mm_ * std::cos(q(2)), c1 * r);
  return pose;
}

Eigen::Matrix<double, 3, kMaxJoints> PhantomPremium15Kinematics::position_jacobian(
    const JointVector& q) const {
  const double s1 = std::sin(q(0));
  const double c1 = std::cos(q(0));
  const double s2 = std::sin(q(1));
  const double c2 = std::cos(q(1));
  const double s3 = std::sin(q(2));
  const double c3 = std::cos(q(2));
  const double r = l1_mm_ * c2 + l2_mm_ * s3;
  Eigen::Matrix<double, 3, kMaxJoints> j = Eigen::Matrix<double, 3, kMaxJoints>::Zero();
  j.col(0) << c1 * r, 0.0, -s1 * r;
  j.col(1) << -s1 * l1_mm_ * s2, l1_mm_ * c2, -c1 * l1_mm_ * s2;
  j.col(2) << s1 * l2_mm_ * c3, l2_mm_ * s3, c1 * l2_mm_ * c3;
  return j;
}

std::size_t PhantomPremium15Kinematics::all_solutions(
    const Eigen::Vector3d& p_mm, const JointVector& seed,
    std::array<Eigen::Vector3d, 4>& solutions) const {
  const Eigen::Vector3d d = p_mm - base_offset_mm_;  // wrist relative to the shoulder
  const double rho = std::hypot(d.x(), d.z());       // distance from the q1 axis
  const double dist = std::hypot(rho, d.y());        // distance from the shoulder
  if (!std::isfinite(dist) || dist > l1_mm_ + l2_mm_ + kReachToleranceMm ||
      dist < std::abs(l1_mm_ - l2_mm_) - kReachToleranceMm) {
    return 0;
  }
  // Planar 2R in (R, y): (R, y) = l1 (cos q2, sin q2) + l2 (cos φ, sin φ), φ = q3 − π/2, and the
  // elbow angle ε = φ − q2 has cos ε = (|P|² − l1² − l2²) / (2 l1 l2).
  const double cos_e = std::clamp(
      (dist * dist - l1_mm_ * l1_mm_ - l2_mm_ * l2_mm_) / (2.0 * l1_mm_ * l2_mm_), -1.0, 1.0);
  const double e = std::acos(cos_e);
  const double seed_q1 = std::isfinite(seed(0)) ? seed(0) : 0.0;
  const double seed_q2 = std::isfinite(seed(1)) ? seed(1) : 0.0;
  std::size_t k = 0;
  for (const double sign : {1.0, -1.0}) {
    const double q1 = rho > kAxisMm ? std::atan2(sign * d.x(), sign * d.z()) : seed_q1;
    const double r = sign * rho;
    for (const double elbow : {e, -e}) {
      double q2 = 0.0;
      if (dist > kAxisMm) {
        q2 = std::atan2(d.y(), r) -
             std::atan2(l2_mm_ * std::sin(elbow), l1_mm_ + l2_mm_ * std::cos(elbow));
      } else {
        q2 = seed_q2;  // folded onto the shoulder (l1 = l2): q2 is free
      }
      solutions[k++] = Eigen::Vector3d(q1, q2, q2 + elbow + kHalfPi);
    }
  }
  return k;
}

IkResult PhantomPremium15Kinematics::inverse(const IkTarget& target, const JointVector& seed,
                                             JointVector& out) const {
  IkResult result;
  out = JointVector::Zero();
  out.head<3>() = seed.head<3>();
  if (target.has_direction || target.has_orientation) {
    result.status = IkStatus::kUnsupported;  // the gimbal is passive
    return result;
  }
  std::array<Eigen::Vector3d, 4> candidates{};
  const std::size_t count =
      kin::finite(target.position_mm) ? all_solutions(target.position_mm, seed, candidates) : 0;
  if (count == 0) {
    result.status = IkStatus::kUnreachable;
    return result;
  }
  Eigen::Vector3d s = seed.head<3>();
  for (Eigen::Index i = 0; i < 3; ++i) {
    if (!std::isfinite(s(i))) s(i) = 0.0;
  }
  double best_d2 = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  for (std::size_t c = 0; c < count; ++c) {
    Eigen::Vector3d q;
    bool ok = true;
    for (std::size_t i = 0; i < kJoints && ok; ++i) {
      ok = kin::wrap_into_range(candidates[c](ix(i)), s(ix(i)), range_[i], q(ix(i)));
    }
    if (!ok) continue;
    const double d2 = (q - s).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = q;
    }
  }
  if (!std::isfinite(best_d2)) {
    result.status = IkStatus::kJointLimit;
    return result;
  }
  out.head<3>() = best;
  result.position_error_mm = (forward(out).position_mm - target.position_mm).norm();
  const Eigen::Matrix3d j = position_jacobian(out).leftCols<3>();
  const double sigma_min = Eigen::JacobiSVD<Eigen::Matrix3d>(j).singularValues()(2);
  result.status = sigma_min < kSingularThreshold * 0.5 * (l1_mm_ + l2_mm_) ? IkStatus::kNearSingular
                                                                           : IkStatus::kOk;
  return result;
}

}  // namespace sonoservo::fw
