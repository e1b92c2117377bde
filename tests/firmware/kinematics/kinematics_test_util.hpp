// Shared helpers of the kinematics tests: deterministic randomness (seeds printed), robot
// configurations used throughout, finite-difference Jacobians, angle measures.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <random>

#include "kinematics/kinematics.hpp"

namespace sonoservo::fw::kintest {

inline constexpr double kPi = std::numbers::pi;

/// mt19937_64 (its output sequence is fixed by the standard) mapped to doubles by hand, so a
/// seed gives the same samples with every standard library.
class Rng {
 public:
  Rng(const char* what, std::uint64_t seed) : gen_(seed) {
    std::printf("[ kinematics ] %s: seed %" PRIu64 "\n", what, seed);
  }
  double uniform(double lo, double hi) {
    const double u = static_cast<double>(gen_() >> 11) * 0x1.0p-53;  // [0, 1)
    return lo + (hi - lo) * u;
  }
  Eigen::Vector3d unit_vector() {
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d v(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      const double n = v.norm();
      if (n > 0.1 && n <= 1.0) return v / n;
    }
    return Eigen::Vector3d::UnitX();
  }
  /// Joints uniform within the first n ranges, kept `margin` inside each limit.
  JointVector joints(const KinematicsConfig& c, double margin = 0.0) {
    JointVector q = JointVector::Zero();
    for (std::size_t i = 0; i < c.n_joints; ++i) {
      q(static_cast<Eigen::Index>(i)) = uniform(c.range[i].min + margin, c.range[i].max - margin);
    }
    return q;
  }
  /// q plus a perturbation of up to ±`rad` on revolute and ±`mm` on prismatic joints.
  JointVector near(const KinematicsConfig& c, const JointVector& q, double rad, double mm);

 private:
  std::mt19937_64 gen_;
};

inline bool is_prismatic(const KinematicsConfig& c, std::size_t i) {
  switch (c.type) {
    case KinematicsType::kCartesian3:
      return true;
    case KinematicsType::kPhantomPremium15:
      return false;
    case KinematicsType::kArm5:
      return i == 2;
    case KinematicsType::kSerialDh:
      return c.dh[i].type == JointType::kPrismatic;
  }
  return false;
}

inline JointVector Rng::near(const KinematicsConfig& c, const JointVector& q, double rad,
                             double mm) {
  JointVector s = q;
  for (std::size_t i = 0; i < c.n_joints; ++i) {
    const double d = is_prismatic(c, i) ? mm : rad;
    s(static_cast<Eigen::Index>(i)) += uniform(-d, d);
  }
  return s;
}

inline DhLink link(JointType type, double a_mm, double alpha_rad, double d_mm,
                   double theta_rad = 0.0) {
  DhLink l;
  l.type = type;
  l.a_mm = a_mm;
  l.alpha_rad = alpha_rad;
  l.d_mm = d_mm;
  l.theta_rad = theta_rad;
  return l;
}
inline constexpr JointType R = JointType::kRevolute;
inline constexpr JointType P = JointType::kPrismatic;

inline void set_range(KinematicsConfig& c, std::size_t i, double lo, double hi) {
  c.range[i].min = lo;
  c.range[i].max = hi;
}

/// PHANToM Premium 1.5, l1 = l2 = 209.55 mm, origin at the shoulder. The ranges are test
/// values, not the device's.
inline KinematicsConfig phantom_config() {
  KinematicsConfig c;
  c.type = KinematicsType::kPhantomPremium15;
  c.n_joints = 3;
  c.l1_mm = 209.55;
  c.l2_mm = 209.55;
  set_range(c, 0, -1.0, 1.0);
  set_range(c, 1, -0.3, 1.5);
  set_range(c, 2, -0.6, 1.8);
  return c;
}

/// Test geometry of the 5-DOF arm, consistent with the report's joint list but not Robodoc's
/// real dimensions: a SCARA (a1 = 300, a2 = 250, base height 400 mm), a vertical slide, joint 4
/// about −y and joint 5 about z at q = 0, both through the wrist, and a 150 mm probe
/// perpendicular to joint 5 (along +x at q = 0). Closed form applies.
inline KinematicsConfig arm5_config() {
  KinematicsConfig c;
  c.type = KinematicsType::kArm5;
  c.n_joints = 5;
  c.dh[0] = link(R, 300.0, 0.0, 400.0);
  c.dh[1] = link(R, 250.0, 0.0, 0.0);
  c.dh[2] = link(P, 0.0, kPi / 2, 0.0);
  c.dh[3] = link(R, 0.0, -kPi / 2, 0.0);
  c.dh[4] = link(R, 0.0, kPi / 2, 0.0, kPi / 2);
  c.tool_mm = Eigen::Vector3d(0.0, 0.0, 150.0);
  set_range(c, 0, -2.5, 2.5);
  set_range(c, 1, -2.5, 2.5);
  set_range(c, 2, -250.0, 0.0);
  set_range(c, 3, -1.5, 1.5);
  set_range(c, 4, -3.0, 3.0);
  return c;
}

/// The same arm with offsets that break the closed form (a 20 mm link between the wrist axes,
/// the probe 40 mm off joint 5's axis): position + direction goes to damped least squares.
inline KinematicsConfig arm5_offset_config() {
  KinematicsConfig c = arm5_config();
  c.dh[3].a_mm = 20.0;
  c.dh[4].d_mm = 40.0;
  c.tool_mm = Eigen::Vector3d(0.0, 10.0, 150.0);
  return c;
}

/// PUMA 560, standard DH (Corke's table), 100 mm flange tool; test ranges.
inline KinematicsConfig puma560_config() {
  KinematicsConfig c;
  c.type = KinematicsType::kSerialDh;
  c.n_joints = 6;
  c.dh[0] = link(R, 0.0, kPi / 2, 0.0);
  c.dh[1] = link(R, 431.8, 0.0, 0.0);
  c.dh[2] = link(R, 20.32, -kPi / 2, 150.05);
  c.dh[3] = link(R, 0.0, kPi / 2, 431.8);
  c.dh[4] = link(R, 0.0, -kPi / 2, 0.0);
  c.dh[5] = link(R, 0.0, 0.0, 0.0);
  c.tool_mm = Eigen::Vector3d(0.0, 0.0, 100.0);
  set_range(c, 0, -2.8, 2.8);
  set_range(c, 1, -3.9, 0.8);
  set_range(c, 2, -0.8, 3.9);
  set_range(c, 3, -2.5, 2.5);
  set_range(c, 4, -1.7, 1.7);
  set_range(c, 5, -3.0, 3.0);
  return c;
}

/// A 7-DOF redundant arm (KUKA iiwa-like standard DH), test ranges.
inline KinematicsConfig arm7_config() {
  KinematicsConfig c;
  c.type = KinematicsType::kSerialDh;
  c.n_joints = 7;
  c.dh[0] = link(R, 0.0, -kPi / 2, 340.0);
  c.dh[1] = link(R, 0.0, kPi / 2, 0.0);
  c.dh[2] = link(R, 0.0, kPi / 2, 400.0);
  c.dh[3] = link(R, 0.0, -kPi / 2, 0.0);
  c.dh[4] = link(R, 0.0, -kPi / 2, 400.0);
  c.dh[5] = link(R, 0.0, kPi / 2, 0.0);
  c.dh[6] = link(R, 0.0, 0.0, 126.0);
  const double lim[7] = {2.9, 2.0, 2.9, 2.0, 2.9, 2.0, 3.0};
  for (std::size_t i = 0; i < 7; ++i) set_range(c, i, -lim[i], lim[i]);
  return c;
}

/// Stanford arm (RRP + spherical wrist, standard DH), stroke 300 … 800 mm; test ranges.
inline KinematicsConfig stanford_config() {
  KinematicsConfig c;
  c.type = KinematicsType::kSerialDh;
  c.n_joints = 6;
  c.dh[0] = link(R, 0.0, -kPi / 2, 412.0);
  c.dh[1] = link(R, 0.0, kPi / 2, 154.0);
  c.dh[2] = link(P, 0.0, 0.0, 0.0);
  c.dh[3] = link(R, 0.0, -kPi / 2, 0.0);
  c.dh[4] = link(R, 0.0, kPi / 2, 0.0);
  c.dh[5] = link(R, 0.0, 0.0, 263.0);
  set_range(c, 0, -2.8, 2.8);
  set_range(c, 1, -1.6, 1.6);
  set_range(c, 2, 300.0, 800.0);
  set_range(c, 3, -2.8, 2.8);
  set_range(c, 4, -1.6, 1.6);
  set_range(c, 5, -2.8, 2.8);
  return c;
}

/// Planar two-link arm in the base x–y plane: a1 = 100 mm, a2 = 50 mm.
inline KinematicsConfig planar2_config() {
  KinematicsConfig c;
  c.type = KinematicsType::kSerialDh;
  c.n_joints = 2;
  c.dh[0] = link(R, 100.0, 0.0, 0.0);
  c.dh[1] = link(R, 50.0, 0.0, 0.0);
  set_range(c, 0, -kPi, kPi);
  set_range(c, 1, -kPi, kPi);
  return c;
}

/// Central-difference position Jacobian (3 × n in 3 × kMaxJoints).
inline Eigen::Matrix<double, 3, kMaxJoints> numeric_jacobian(const Kinematics& k,
                                                             const JointVector& q, double h) {
  Eigen::Matrix<double, 3, kMaxJoints> j = Eigen::Matrix<double, 3, kMaxJoints>::Zero();
  for (std::size_t i = 0; i < k.n_joints(); ++i) {
    JointVector qp = q;
    JointVector qm = q;
    qp(static_cast<Eigen::Index>(i)) += h;
    qm(static_cast<Eigen::Index>(i)) -= h;
    j.col(static_cast<Eigen::Index>(i)) =
        (k.forward(qp).position_mm - k.forward(qm).position_mm) / (2.0 * h);
  }
  return j;
}

inline double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

inline Eigen::Vector3d tool_axis(const ToolPose& p) {
  return p.orientation.toRotationMatrix().col(2);
}

inline bool solved(IkStatus s) {
  return s == IkStatus::kOk || s == IkStatus::kNearSingular;
}

inline bool within_ranges(const KinematicsConfig& c, const JointVector& q, double slack = 1e-9) {
  for (std::size_t i = 0; i < c.n_joints; ++i) {
    const double v = q(static_cast<Eigen::Index>(i));
    if (!(v >= c.range[i].min - slack && v <= c.range[i].max + slack)) return false;
  }
  for (std::size_t i = c.n_joints; i < kMaxJoints; ++i) {
    if (q(static_cast<Eigen::Index>(i)) != 0.0) return false;
  }
  return true;
}

inline const char* name(IkStatus s) {
  switch (s) {
    case IkStatus::kOk:
      return "kOk";
    case IkStatus::kUnreachable:
      return "kUnreachable";
    case IkStatus::kJointLimit:
      return "kJointLimit";
    case IkStatus::kNearSingular:
      return "kNearSingular";
    case IkStatus::kNotConverged:
      return "kNotConverged";
    case IkStatus::kUnsupported:
      return "kUnsupported";
  }
  return "?";
}

}  // namespace sonoservo::fw::kintest
