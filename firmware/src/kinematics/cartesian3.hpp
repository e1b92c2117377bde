// Three prismatic axes along base x, y, z (the small simulated robot): q = (x, y, z) [mm].
#pragma once

#include <array>
#include <cstddef>

#include "kinematics/kinematics.hpp"

namespace sonoservo::fw {

/// p = q + tool_mm; the orientation is the identity. IK is exact: q = p − tool_mm, kJointLimit
/// when that leaves the ranges. Only position targets (kUnsupported for direction/orientation).
class Cartesian3Kinematics final : public Kinematics {
 public:
  static constexpr std::size_t kJoints = 3;
  /// `config` must pass validate_kinematics_config (kinematics/factory.hpp).
  explicit Cartesian3Kinematics(const KinematicsConfig& config);

  [[nodiscard]] std::size_t n_joints() const override { return kJoints; }
  [[nodiscard]] ToolPose forward(const JointVector& q) const override;
  IkResult inverse(const IkTarget& target, const JointVector& seed,
                   JointVector& out) const override;
  [[nodiscard]] Eigen::Matrix<double, 3, kMaxJoints> position_jacobian(
      const JointVector& q) const override;

 private:
  std::array<JointRange, kJoints> range_{};
  Eigen::Vector3d tool_mm_ = Eigen::Vector3d::Zero();
};

}  // namespace sonoservo::fw
