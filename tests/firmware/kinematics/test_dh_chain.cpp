// DH chains: forward kinematics against hand-computed poses, Jacobians against finite
// differences.
#include <gtest/gtest.h>

#include "kinematics/dh_chain.hpp"
#include "kinematics/serial_dh.hpp"
#include "kinematics_test_util.hpp"

namespace sonoservo::fw {
namespace {

using namespace kintest;

JointVector joints(std::initializer_list<double> v) {
  JointVector q = JointVector::Zero();
  Eigen::Index i = 0;
  for (const double x : v) q(i++) = x;
  return q;
}

void expect_position(const Kinematics& k, const JointVector& q, const Eigen::Vector3d& p) {
  EXPECT_LT((k.forward(q).position_mm - p).norm(), 1e-9) << k.forward(q).position_mm.transpose();
}

TEST(DhChain, PlanarTwoLinkHandComputed) {
  const SerialDhKinematics k(planar2_config());
  // p = (a1 cos q1 + a2 cos(q1 + q2), a1 sin q1 + a2 sin(q1 + q2), 0), a1 = 100, a2 = 50.
  expect_position(k, joints({0, 0}), {150, 0, 0});
  // q = (90°, −90°): (100·0 + 50·1, 100·1 + 50·0) = (50, 100).
  expect_position(k, joints({kPi / 2, -kPi / 2}), {50, 100, 0});
  // q = (60°, 60°): (100·½ + 50·cos 120°, 100·(√3/2) + 50·sin 120°) = (25, 129.903810568).
  expect_position(k, joints({kPi / 3, kPi / 3}), {25, 150 * std::sqrt(3.0) / 2, 0});
  // Tool frame: rotated by q1 + q2 about z.
  const ToolPose p = k.forward(joints({kPi / 3, kPi / 3}));
  EXPECT_TRUE(p.orientation.isApprox(
      Eigen::Quaterniond(Eigen::AngleAxisd(2 * kPi / 3, Eigen::Vector3d::UnitZ()))));
}

TEST(DhChain, Puma560HandComputed) {
  const SerialDhKinematics k(puma560_config());
  // q = 0: A1 = Rx(90°) ⇒ R01 = Rx(90°). A2 = Tx(431.8) ⇒ o2 = (431.8, 0, 0), R02 = Rx(90°).
  // A3 = Tz(150.05) Tx(20.32) Rx(−90°) ⇒ o3 = o2 + Rx(90°)(20.32, 0, 150.05)
  //    = (452.12, −150.05, 0), R03 = I. A4 = Tz(431.8) Rx(90°) ⇒ o4 = (452.12, −150.05, 431.8),
  // R04 = Rx(90°); A5 = Rx(−90°) ⇒ R05 = I; A6 = I. Tool 100 mm along z6 = +z:
  // p = (452.12, −150.05, 531.8), R = I.
  expect_position(k, joints({0, 0, 0, 0, 0, 0}), {452.12, -150.05, 531.8});
  EXPECT_TRUE(
      k.forward(joints({0, 0, 0, 0, 0, 0})).orientation.isApprox(Eigen::Quaterniond::Identity()));
  // q1 = 90° turns all of it about base z: (x, y) → (−y, x) = (150.05, 452.12).
  expect_position(k, joints({kPi / 2, 0, 0, 0, 0, 0}), {150.05, 452.12, 531.8});
  // q5 = 90°: joint 5 turns about z4 = Rx(90°)·z = −y through the wrist o4; the tool (100 mm
  // along +z) turns by 90° about −y onto −x: p = o4 − (100, 0, 0) = (352.12, −150.05, 431.8).
  expect_position(k, joints({0, 0, 0, 0, kPi / 2, 0}), {352.12, -150.05, 431.8});
  EXPECT_LT(
      (tool_axis(k.forward(joints({0, 0, 0, 0, kPi / 2, 0}))) - Eigen::Vector3d(-1, 0, 0)).norm(),
      1e-12);
}

TEST(DhChain, PrismaticJointSlidesAlongZ) {
  const SerialDhKinematics k(stanford_config());
  // q = (0, 0, 500, 0, 0, 0): o1 = (0, 0, 412), R01 = Rx(−90°); A2 = Tz(154) Rx(90°) ⇒
  // o2 = o1 + Rx(−90°)(0, 0, 154) = (0, 154, 412), R02 = I; the slide adds 500 along z2 = +z,
  // the wrist nothing, and d6 = 263 along +z: p = (0, 154, 1175).
  expect_position(k, joints({0, 0, 500, 0, 0, 0}), {0, 154, 1175});
  expect_position(k, joints({0, 0, 600, 0, 0, 0}), {0, 154, 1275});
  // q2 = 90° turns the (0, 0, 763) above o1 (the 154 mm offset lies on the axis) about z1 = +y
  // onto +x: p = (763, 154, 412).
  expect_position(k, joints({0, kPi / 2, 500, 0, 0, 0}), {763, 154, 412});
}

TEST(DhChain, GeometricJacobianMatchesFiniteDifferences) {
  for (const KinematicsConfig& c :
       {puma560_config(), arm7_config(), stanford_config(), planar2_config()}) {
    const DhChain chain(c.dh, c.n_joints, c.range, c.tool_mm);
    Rng rng("DhChain.GeometricJacobianMatchesFiniteDifferences", 100 + c.n_joints);
    for (int s = 0; s < 100; ++s) {
      const JointVector q = rng.joints(c);
      ChainFrames f;
      chain.frames(q, f);
      const GeometricJacobian j = chain.jacobian(f);
      constexpr double h = 1e-6;
      for (std::size_t i = 0; i < c.n_joints; ++i) {
        const auto ii = static_cast<Eigen::Index>(i);
        JointVector qp = q;
        JointVector qm = q;
        qp(ii) += h;
        qm(ii) -= h;
        ChainFrames fp;
        ChainFrames fm;
        chain.frames(qp, fp);
        chain.frames(qm, fm);
        const Eigen::Vector3d v = (fp.tool_mm - fm.tool_mm) / (2 * h);
        const Eigen::AngleAxisd dr(Eigen::Matrix3d(fp.rotation * fm.rotation.transpose()));
        const Eigen::Vector3d w = dr.angle() * dr.axis() / (2 * h);
        EXPECT_LT((j.block<3, 1>(0, ii) - v).norm(), 1e-4) << "joint " << i;
        EXPECT_LT((j.block<3, 1>(3, ii) - w).norm(), 1e-7) << "joint " << i;
      }
      EXPECT_TRUE(j.rightCols(static_cast<Eigen::Index>(kMaxJoints - c.n_joints)).isZero());
    }
  }
}

TEST(DhChain, PositionJacobianOfSerialChainMatchesFiniteDifferences) {
  const KinematicsConfig c = arm7_config();
  const SerialDhKinematics k(c);
  Rng rng("DhChain.PositionJacobianOfSerialChainMatchesFiniteDifferences", 9);
  for (int s = 0; s < 100; ++s) {
    const JointVector q = rng.joints(c);
    EXPECT_LT((k.position_jacobian(q) - numeric_jacobian(k, q, 1e-6)).cwiseAbs().maxCoeff(), 1e-4);
  }
}

TEST(DhChain, ReachBoundHoldsEverywhere) {
  for (const KinematicsConfig& c : {puma560_config(), arm7_config(), stanford_config()}) {
    const DhChain chain(c.dh, c.n_joints, c.range, c.tool_mm);
    Rng rng("DhChain.ReachBoundHoldsEverywhere", 40 + c.n_joints);
    for (int s = 0; s < 500; ++s) {
      EXPECT_LE(chain.pose(rng.joints(c)).position_mm.norm(), chain.reach_bound_mm());
    }
  }
}

}  // namespace
}  // namespace sonoservo::fw
