#include "kinematics/cartesian3.hpp"

#include "kinematics/joint_limits.hpp"

namespace sonoservo::fw {

using kin::ix;

Cartesian3Kinematics::Cartesian3Kinematics(const KinematicsConfig& config)
    : tool_mm_(config.tool_mm) {
  for (std::size_t i = 0; i < kJoints; ++i) range_[i] = config.range[i];
}

ToolPose Cartesian3Kinematics::forward(const JointVector& q) const {
  ToolPose pose;
  pose.position_mm = q.head<3>() + tool_mm_;
  return pose;
}

IkResult Cartesian3Kinematics::inverse(const IkTarget& target, const JointVector& seed,
                                       JointVector& out) const {
  IkResult result;
  out = JointVector::Zero();
  out.head<3>() = seed.head<3>();
  if (target.has_direction || target.has_orientation) {
    result.status = IkStatus::kUnsupported;
    return result;
  }
  if (!kin::finite(target.position_mm)) {
    result.status = IkStatus::kUnreachable;
    return result;
  }
  const Eigen::Vector3d q = target.position_mm - tool_mm_;
  for (std::size_t i = 0; i < kJoints; ++i) {
    if (!kin::within(range_[i], q(ix(i)))) {
      result.status = IkStatus::kJointLimit;
      return result;
    }
  }
  for (std::size_t i = 0; i < kJoints; ++i) out(ix(i)) = kin::clamp_to(range_[i], q(ix(i)));
  result.position_error_mm = (forward(out).position_mm - target.position_mm).norm();
  return result;
}

Eigen::Matrix<double, 3, kMaxJoints> Cartesian3Kinematics::position_jacobian(
    const JointVector& /*q*/) const {
  Eigen::Matrix<double, 3, kMaxJoints> j = Eigen::Matrix<double, 3, kMaxJoints>::Zero();
  j.block<3, 3>(0, 0).setIdentity();
  return j;
}

}  // namespace sonoservo::fw
