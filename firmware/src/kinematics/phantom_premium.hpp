// PHANToM Premium 1.5 (SensAble): three actuated revolute joints; the passive 3-DOF gimbal's
// centre, the wrist, is the tool point the servoing paper commands (its p_W, eq. 3 and 9).
//
// Model: M. C. Çavuşoğlu, D. Feygin, F. Tendick, "A critical study of the mechanical and
// electrical properties of the PHANToM haptic interface and improvements for high performance
// control", Presence 11(6), 2002, in the form it is commonly reproduced (the paper's figure was
// not available to us: check the sign of x against the device). Base frame: y up, z horizontal
// towards the user, x = y × z (the user's right); joint 1 turns the base about
// the vertical (y) axis through the shoulder, joint 2 raises the upper arm (l1, shoulder to
// elbow; q2 = 0 horizontal, pointing along +z), joint 3 is the forearm's (l2, elbow to wrist)
// angle measured against the vertical, absolute rather than relative to the upper arm (the
// capstan drive of the PHANToM moves it from the base; q3 = 0 forearm pointing straight down):
//
//   x = sin q1 · (l1 cos q2 + l2 sin q3)
//   y = l2 − l2 cos q3 + l1 sin q2
//   z = −l1 + cos q1 · (l1 cos q2 + l2 sin q3)
//
// whose origin is the wrist at q = 0; the shoulder (where the q1 and q2 axes meet) sits at
// (0, l2, −l1) in that frame. Here the base frame has the same axes and its origin where the
// board puts it: KinematicsConfig::base_offset_mm is the shoulder in the base frame, and
//
//   p_base = base_offset_mm + ( sin q1 · R,  l1 sin q2 − l2 cos q3,  cos q1 · R ),
//   R = l1 cos q2 + l2 sin q3  (the wrist's signed distance from the q1 axis).
//
// base_offset_mm = cavusoglu_base_offset_mm(l1, l2) = (0, l2, −l1) reproduces the paper's
// frame exactly; the default (zero) puts the origin at the shoulder. Premium 1.5:
// l1 = l2 = 209.55 mm (8.25 in).
//
// IK is closed form: q1 = atan2(±x, ±z) (two signs of R), then a planar 2R problem in (R, y)
// with absolute link angles q2 and q3 − π/2 (two elbows), so up to four solutions. Each angle is
// taken as the 2π representative nearest the seed that lies in its range; the solution nearest
// the seed (Euclidean in joint space) among those within every range wins. On the q1 axis
// (R = 0) q1 keeps the seed's value. The limits are the board's box limits only: the real
// device's coupling limit on q3 − q2 (upper arm against forearm) is not modelled.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>

#include "kinematics/kinematics.hpp"

namespace sonoservo::fw {

class PhantomPremium15Kinematics final : public Kinematics {
 public:
  static constexpr std::size_t kJoints = 3;
  /// Wrist points within this of the reachable shell still count as reachable [mm].
  static constexpr double kReachToleranceMm = 1e-7;
  /// σ_min(J) / ((l1 + l2) / 2) below which a solution is reported kNearSingular (it stays
  /// exact); the same threshold as the numeric solvers' default (NumericIkOptions).
  static constexpr double kSingularThreshold = 0.02;

  /// `config` must pass validate_kinematics_config (kinematics/factory.hpp).
  explicit PhantomPremium15Kinematics(const KinematicsConfig& config);

  [[nodiscard]] std::size_t n_joints() const override { return kJoints; }
  /// The wrist position; the orientation is the identity (the gimbal is passive and unread).
  [[nodiscard]] ToolPose forward(const JointVector& q) const override;
  IkResult inverse(const IkTarget& target, const JointVector& seed,
                   JointVector& out) const override;
  [[nodiscard]] Eigen::Matrix<double, 3, kMaxJoints> position_jacobian(
      const JointVector& q) const override;

  /// Every closed-form solution for wrist point `p_mm` (base frame), before any range check or
  /// 2π choice: 4 entries (2 signs of R × 2 elbows; duplicates on singular points), or 0 when
  /// the point is out of reach. `seed` supplies q1 on the q1 axis and q2 at the shoulder.
  std::size_t all_solutions(const Eigen::Vector3d& p_mm, const JointVector& seed,
                            std::array<Eigen::Vector3d, 4>& solutions) const;

  /// The base offset that makes the base frame Çavuşoğlu et al.'s (origin: wrist at q = 0).
  static Eigen::Vector3d cavusoglu_base_offset_mm(double l1_mm, double l2_mm) {
    return {0.0, l2_mm, -l1_mm};
  }

 private:
  double l1_mm_;
  double l2_mm_;
  Eigen::Vector3d base_offset_mm_;
  std::array<JointRange, kJoints> range_{};
};

}  // namespace sonoservo::fw
