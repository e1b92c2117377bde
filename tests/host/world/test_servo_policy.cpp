#include <gtest/gtest.h>

#include <cmath>

#include "world/servo_policy.hpp"

namespace sonoservo::world {
namespace {

Eigen::Isometry3d registration() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(10, -200, 150);
  return T;
}

TEST(InstrumentServo, ClosedLoopAddsTheRotatedImageErrorToTheRobotTip) {
  ServoOptions o;
  o.gain = 0.5;
  const Eigen::Isometry3d T = registration();
  InstrumentServo s(o, T);
  s.set_target({50, 60, 70});
  ServoInput in{true, {48, 61, 69}, {1, 2, 3}};
  const ServoOutput out = s.update(in);
  ASSERT_TRUE(out.valid);
  const Eigen::Vector3d expected =
      Eigen::Vector3d(1, 2, 3) + 0.5 * (T.linear() * Eigen::Vector3d(2, -1, 1));
  EXPECT_LT((out.goal_robot_mm - expected).norm(), 1e-9);
  EXPECT_NEAR(out.error_image_mm, std::sqrt(6.0), 1e-9);
}

TEST(InstrumentServo, AbsoluteMappingIsThePapersEquationTwo) {
  ServoOptions o;
  o.mapping = Mapping::kAbsolute;
  o.max_step_mm = 0.0;
  const Eigen::Isometry3d T = registration();
  InstrumentServo s(o, T);
  s.set_target({50, 60, 70});
  const ServoOutput out = s.update({true, {40, 60, 70}, {0, 0, 0}});
  ASSERT_TRUE(out.valid);
  EXPECT_LT((out.goal_robot_mm - T * Eigen::Vector3d(50, 60, 70)).norm(), 1e-9);
}

TEST(InstrumentServo, LostTrackingGivesAnInvalidGoal) {
  InstrumentServo s({}, registration());
  s.set_target({50, 60, 70});
  EXPECT_FALSE(s.update({false, {50, 60, 70}, {0, 0, 0}}).valid);
  const double nan = std::nan("");
  EXPECT_FALSE(s.update({true, {nan, 60, 70}, {0, 0, 0}}).valid);
}

TEST(InstrumentServo, LargeErrorsAreApproachedInBoundedSteps) {
  ServoOptions o;
  o.gain = 1.0;
  o.max_step_mm = 5.0;
  InstrumentServo s(o, Eigen::Isometry3d::Identity());
  s.set_target({100, 0, 0});
  const ServoOutput out = s.update({true, {0, 0, 0}, {7, 7, 7}});
  EXPECT_NEAR((out.goal_robot_mm - Eigen::Vector3d(7, 7, 7)).norm(), 5.0, 1e-9);
  EXPECT_GT(out.goal_robot_mm.x(), 7.0);
}

TEST(InstrumentServo, WaypointsAimAheadOnTheStraightImagePath) {
  ServoOptions o;
  o.gain = 1.0;
  o.waypoint_spacing_mm = 4.0;
  o.max_step_mm = 0.0;
  InstrumentServo s(o, Eigen::Isometry3d::Identity());
  s.update({true, {0, 0, 50}, {0, 0, 0}});  // the tip before the target is given
  s.set_target({0, 0, 90});
  // The tip has drifted 3 mm sideways at 10 mm along: the carrot is back on the path, 4 ahead.
  const ServoOutput out = s.update({true, {3, 0, 60}, {0, 0, 0}});
  EXPECT_LT((out.carrot_image_mm - Eigen::Vector3d(0, 0, 64)).norm(), 1e-9);
  EXPECT_LT((out.goal_robot_mm - Eigen::Vector3d(-3, 0, 4)).norm(), 1e-9);
  // Near the end the carrot is the target itself.
  EXPECT_LT(
      (s.update({true, {0, 0, 88}, {0, 0, 0}}).carrot_image_mm - Eigen::Vector3d(0, 0, 90)).norm(),
      1e-9);
}

}  // namespace
}  // namespace sonoservo::world
