// A serial chain of standard Denavit–Hartenberg links (pure logic, fixed size): forward
// kinematics with every joint frame, and the geometric Jacobian of the tool point.
//
// Frame 0 is the base frame. Link i (1-based) maps frame i to frame i−1:
//   T_{i−1,i} = Rz(θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i),
// with the joint variable added to θ_i (revolute) or d_i (prismatic), so joint i turns about, or
// slides along, the z axis of frame i−1. The tool point is `tool_mm` in frame n; the tool frame
// is frame n translated to it (its z axis is the tool axis).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstddef>

#include "kinematics/kinematics.hpp"

namespace sonoservo::fw {

/// Joint axes and tool frame of a chain at one configuration, all in the base frame.
struct ChainFrames {
  /// Origin and z axis of frames 0 … n−1: joint i (0-based) acts about/along axis_z[i] through
  /// origin_mm[i].
  std::array<Eigen::Vector3d, kMaxJoints> origin_mm{};
  std::array<Eigen::Vector3d, kMaxJoints> axis_z{};
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< R_base_tool (= R_0_n)
  Eigen::Vector3d tool_mm = Eigen::Vector3d::Zero();       ///< tool point in the base frame
};

/// Geometric Jacobian at the tool point: rows 0–2 linear velocity [mm/rad or mm/mm], rows 3–5
/// angular velocity [rad/rad, 0 for prismatic joints]; columns past n are zero.
using GeometricJacobian = Eigen::Matrix<double, 6, kMaxJoints>;

class DhChain {
 public:
  DhChain() = default;
  /// The first `n_joints` links of `links` (n_joints ≤ kMaxJoints, checked by the factory's
  /// validation), their joint ranges, and the tool point in the last link frame.
  DhChain(const std::array<DhLink, kMaxJoints>& links, std::size_t n_joints,
          const std::array<JointRange, kMaxJoints>& range, const Eigen::Vector3d& tool_mm);

  [[nodiscard]] std::size_t n_joints() const { return n_; }
  [[nodiscard]] const DhLink& link(std::size_t i) const { return links_[i]; }
  [[nodiscard]] const JointRange& range(std::size_t i) const { return range_[i]; }
  [[nodiscard]] bool prismatic(std::size_t i) const {
    return links_[i].type == JointType::kPrismatic;
  }

  /// T_{i−1,i} of link i (0-based) at joint value q_i.
  [[nodiscard]] Eigen::Isometry3d link_transform(std::size_t i, double q_i) const;
  void frames(const JointVector& q, ChainFrames& out) const;
  [[nodiscard]] ToolPose pose(const JointVector& q) const;
  /// Geometric Jacobian at the configuration `f` was computed for.
  [[nodiscard]] GeometricJacobian jacobian(const ChainFrames& f) const;

  /// An upper bound on |tool point| over all joint values within range [mm] (sum of the link
  /// translations, prismatic strokes at their largest, and the tool offset).
  [[nodiscard]] double reach_bound_mm() const { return reach_bound_mm_; }
  /// Characteristic length of the chain [mm] (≥ 1): half the sum of |a|, |d| and |tool|, about
  /// a typical lever arm; numeric IK divides lengths by it so that millimetres and radians weigh
  /// alike.
  [[nodiscard]] double length_scale_mm() const { return length_scale_mm_; }

 private:
  std::array<DhLink, kMaxJoints> links_{};
  std::array<JointRange, kMaxJoints> range_{};
  std::array<double, kMaxJoints> cos_alpha_{};
  std::array<double, kMaxJoints> sin_alpha_{};
  std::size_t n_ = 0;
  Eigen::Vector3d tool_mm_ = Eigen::Vector3d::Zero();
  double reach_bound_mm_ = 0.0;
  double length_scale_mm_ = 1.0;
};

}  // namespace sonoservo::fw
