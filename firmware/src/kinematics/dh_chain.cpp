#include "kinematics/dh_chain.hpp"

#include <algorithm>
#include <cmath>

#include "kinematics/joint_limits.hpp"

namespace sonoservo::fw {

using kin::ix;

DhChain::DhChain(const std::array<DhLink, kMaxJoints>& links, std::size_t n_joints,
                 const std::array<JointRange, kMaxJoints>& range, const Eigen::Vector3d& tool_mm)
    : links_(links), range_(range), n_(std::min(n_joints, kMaxJoints)), tool_mm_(tool_mm) {
  double reach = tool_mm_.norm();
  double scale = tool_mm_.norm();
  for (std::size_t i = 0; i < n_; ++i) {
    const DhLink& l = links_[i];
    cos_alpha_[i] = std::cos(l.alpha_rad);
    sin_alpha_[i] = std::sin(l.alpha_rad);
    double d_max = std::abs(l.d_mm);
    if (l.type == JointType::kPrismatic) {
      d_max = std::max(std::abs(l.d_mm + range_[i].min), std::abs(l.d_mm + range_[i].max));
    }
    reach += std::hypot(l.a_mm, d_max);
    scale += std::abs(l.a_mm) + std::abs(l.d_mm);
  }
  reach_bound_mm_ = reach;
  length_scale_mm_ = std::max(0.5 * scale, 1.0);
}

Eigen::Isometry3d DhChain::link_transform(std::size_t i, double q_i) const {
  const DhLink& l = links_[i];
  double theta = l.theta_rad;
  double d = l.d_mm;
  if (l.type == JointType::kPrismatic) {
    d += q_i;
  } else {
    theta += q_i;
  }
  const double ct = std::cos(theta);
  const double st = std::sin(theta);
  const double ca = cos_alpha_[i];
  const double sa = sin_alpha_[i];
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  // Rz(θ) Tz(d) Tx(a) Rx(α).
  t.linear() << ct, -st * ca, st * sa,  //
      st, ct * ca, -ct * sa,            //
      0.0, sa, ca;
  t.translation() << l.a_mm * ct, l.a_mm * st, d;
  return t;
}

void DhChain::frames(const JointVector& q, ChainFrames& out) const {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n_; ++i) {
    out.origin_mm[i] = p;
    out.axis_z[i] = r.col(2);
    const Eigen::Isometry3d t = link_transform(i, q(ix(i)));
    p += r * t.translation();
    r = r * t.linear();
  }
  for (std::size_t i = n_; i < kMaxJoints; ++i) {
    out.origin_mm[i].setZero();
    out.axis_z[i].setZero();
  }
  out.rotation = r;
  out.tool_mm = p + r * tool_mm_;
}

ToolPose DhChain::pose(const JointVector& q) const {
  ChainFrames f;
  frames(q, f);
  ToolPose pose;
  pose.position_mm = f.tool_mm;
  pose.orientation = Eigen::Quaterniond(f.rotation).normalized();
  return pose;
}

GeometricJacobian DhChain::jacobian(const ChainFrames& f) const {
  GeometricJacobian j = GeometricJacobian::Zero();
  for (std::size_t i = 0; i < n_; ++i) {
    const Eigen::Vector3d& z = f.axis_z[i];
    if (links_[i].type == JointType::kPrismatic) {
      j.block<3, 1>(0, ix(i)) = z;
    } else {
      j.block<3, 1>(0, ix(i)) = z.cross(f.tool_mm - f.origin_mm[i]);
      j.block<3, 1>(3, ix(i)) = z;
    }
  }
  return j;
}

}  // namespace sonoservo::fw
