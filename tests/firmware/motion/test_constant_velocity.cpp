// Constant-velocity stepper, eq. 9 of the servoing paper.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "motion/constant_velocity.hpp"

namespace sonoservo::fw {
namespace {

using V = Eigen::Vector3d;

void expect_near(const V& a, const V& b, double tol) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}

TEST(ConstantVelocity, Eq9HandComputed) {
  // p_s(0) = 0, p_w = (3, 4, 0): ‖p_w − p_s‖ = 5, unit = (0.6, 0.8, 0).
  // v = 10 mm/s, T = 0.1 s: v·T = 1 mm, so p_s(i) = i·(0.6, 0.8, 0) while 5 − i > 1.
  ConstantVelocityPath cv;
  expect_near(cv.step(V(3, 4, 0), 10.0, 0.1), V(0.6, 0.8, 0), 1e-12);
  EXPECT_EQ(cv.last_status(), StepStatus::kMoving);
  expect_near(cv.step(V(3, 4, 0), 10.0, 0.1), V(1.2, 1.6, 0), 1e-12);
  expect_near(cv.step(V(3, 4, 0), 10.0, 0.1), V(1.8, 2.4, 0), 1e-12);
  expect_near(cv.step(V(3, 4, 0), 10.0, 0.1), V(2.4, 3.2, 0), 1e-12);
  // Remaining ‖(0.6, 0.8, 0)‖ = 1 ≤ v·T: snap to the goal.
  EXPECT_EQ(cv.step(V(3, 4, 0), 10.0, 0.1), V(3, 4, 0));
  EXPECT_EQ(cv.last_status(), StepStatus::kArrived);
}

TEST(ConstantVelocity, SnapsInsteadOfOvershooting) {
  // Goal 2.5 mm away with v·T = 1 mm: 1, 2, then 0.5 left → snap (eq. 9 as published would
  // land at 3, 0.5 mm past the goal, and chatter there).
  ConstantVelocityPath cv(V(0, 0, 10));
  const V goal(0, 0, 12.5);
  EXPECT_NEAR(cv.step(goal, 20.0, 0.05).z(), 11.0, 1e-12);
  EXPECT_NEAR(cv.step(goal, 20.0, 0.05).z(), 12.0, 1e-12);
  EXPECT_EQ(cv.step(goal, 20.0, 0.05), goal);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(cv.step(goal, 20.0, 0.05), goal);
  EXPECT_EQ(cv.last_status(), StepStatus::kArrived);
}

TEST(ConstantVelocity, RetargetIsAVelocityStep) {
  // The behaviour the jerk-limited generator exists to remove: a 90° retarget changes the
  // waypoint velocity from (v, 0, 0) to (0, v, 0) in one sample, a step of v·√2.
  ConstantVelocityPath cv;
  const double v = 10.0;
  const double t = 0.01;
  V prev = cv.waypoint();
  cv.step(V(100, 0, 0), v, t);
  const V v1 = (cv.waypoint() - prev) / t;
  prev = cv.waypoint();
  cv.step(cv.waypoint() + V(0, 100, 0), v, t);
  const V v2 = (cv.waypoint() - prev) / t;
  expect_near(v1, V(10, 0, 0), 1e-9);
  expect_near(v2, V(0, 10, 0), 1e-9);
  EXPECT_NEAR((v2 - v1).norm(), 10.0 * std::sqrt(2.0), 1e-9);
}

TEST(ConstantVelocity, InvalidInputDoesNotMove) {
  ConstantVelocityPath cv(V(1, 2, 3));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(cv.step(V(nan, 0, 0), 1.0, 0.1), V(1, 2, 3));
  EXPECT_EQ(cv.last_status(), StepStatus::kInvalidInput);
  EXPECT_EQ(cv.step(V(0, 0, 0), -1.0, 0.1), V(1, 2, 3));
  EXPECT_EQ(cv.step(V(0, 0, 0), 1.0, -0.1), V(1, 2, 3));
  EXPECT_EQ(cv.step(V(0, 0, 0), nan, 0.1), V(1, 2, 3));
  EXPECT_EQ(cv.last_status(), StepStatus::kInvalidInput);
  // Zero speed is valid and does not move.
  EXPECT_EQ(cv.step(V(0, 0, 0), 0.0, 0.1), V(1, 2, 3));
  EXPECT_EQ(cv.last_status(), StepStatus::kMoving);
  cv.reset(V(0, 0, 0));
  EXPECT_EQ(cv.waypoint(), V(0, 0, 0));
}

}  // namespace
}  // namespace sonoservo::fw
