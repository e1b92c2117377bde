// Cartesian stage: p = q + tool.
#include <gtest/gtest.h>

#include "kinematics/cartesian3.hpp"
#include "kinematics_test_util.hpp"

namespace sonoservo::fw {
namespace {

using namespace kintest;

KinematicsConfig stage_config() {
  KinematicsConfig c;  // kCartesian3, 3 joints
  set_range(c, 0, -100.0, 100.0);
  set_range(c, 1, -50.0, 50.0);
  set_range(c, 2, 0.0, 200.0);
  c.tool_mm = Eigen::Vector3d(1.0, 2.0, -3.0);
  return c;
}

TEST(Cartesian3, ForwardHandComputed) {
  const Cartesian3Kinematics k(stage_config());
  JointVector q = JointVector::Zero();
  // q = 0: p = tool = (1, 2, −3).
  EXPECT_TRUE(k.forward(q).position_mm.isApprox(Eigen::Vector3d(1, 2, -3), 1e-15));
  // q = (10, −20, 30): p = (10 + 1, −20 + 2, 30 − 3) = (11, −18, 27).
  q.head<3>() << 10, -20, 30;
  const ToolPose p = k.forward(q);
  EXPECT_TRUE(p.position_mm.isApprox(Eigen::Vector3d(11, -18, 27), 1e-15));
  EXPECT_TRUE(p.orientation.isApprox(Eigen::Quaterniond::Identity()));
  EXPECT_EQ(k.n_joints(), 3U);
}

TEST(Cartesian3, InverseRoundTrip) {
  const KinematicsConfig c = stage_config();
  const Cartesian3Kinematics k(c);
  Rng rng("Cartesian3.InverseRoundTrip", 11);
  for (int s = 0; s < 1000; ++s) {
    const JointVector q = rng.joints(c);
    IkTarget t;
    t.position_mm = k.forward(q).position_mm;
    JointVector out;
    const IkResult r = k.inverse(t, JointVector::Zero(), out);
    ASSERT_EQ(r.status, IkStatus::kOk);
    EXPECT_LT((out - q).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(r.position_error_mm, 1e-12);
  }
}

TEST(Cartesian3, JointLimitUnreachableAndUnsupported) {
  const Cartesian3Kinematics k(stage_config());
  JointVector seed = JointVector::Zero();
  seed.head<3>() << 5, 6, 7;
  JointVector out;
  IkTarget t;
  t.position_mm = Eigen::Vector3d(0.0, 60.0, 10.0);  // q_y = 58 > 50
  EXPECT_EQ(k.inverse(t, seed, out).status, IkStatus::kJointLimit);
  EXPECT_EQ(out, seed);
  t.position_mm = Eigen::Vector3d(0.0, std::nan(""), 10.0);
  EXPECT_EQ(k.inverse(t, seed, out).status, IkStatus::kUnreachable);
  t.position_mm = Eigen::Vector3d(0.0, 0.0, 10.0);
  t.has_direction = true;
  EXPECT_EQ(k.inverse(t, seed, out).status, IkStatus::kUnsupported);
  EXPECT_EQ(out, seed);
}

TEST(Cartesian3, JacobianMatchesFiniteDifferences) {
  const Cartesian3Kinematics k(stage_config());
  JointVector q = JointVector::Zero();
  q.head<3>() << 3, -4, 5;
  EXPECT_TRUE(k.position_jacobian(q).isApprox(numeric_jacobian(k, q, 1e-3), 1e-9));
  EXPECT_TRUE(k.position_jacobian(q).rightCols<5>().isZero());
}

}  // namespace
}  // namespace sonoservo::fw
