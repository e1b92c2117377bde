// Port projection, eq. 3 of the servoing paper, and its inverse.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "motion/port_projection.hpp"

namespace sonoservo::fw {
namespace {

using V = Eigen::Vector3d;

void expect_near(const V& a, const V& b, double tol) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}

TEST(PortProjection, Eq3HandComputedPortAtOrigin) {
  // b = 0, p_R = (30, 40, 0): p_R − b = (30, 40, 0), ‖·‖ = 50, unit = (0.6, 0.8, 0).
  // δ = 100: p_W = (30, 40, 0) + 100·(0.6, 0.8, 0) = (90, 120, 0).
  PortGeometry g;
  g.instrument_length_mm = 100.0;
  V w = V::Constant(-1.0);
  ASSERT_EQ(wrist_from_tip(g, V(30, 40, 0), w), PortStatus::kOk);
  expect_near(w, V(90, 120, 0), 1e-12);
}

TEST(PortProjection, Eq3HandComputedOffsetPort) {
  // b = (10, −20, 5), p_R = (13, −16, 17): p_R − b = (3, 4, 12), ‖·‖ = 13.
  // δ = 26: p_W = p_R + (26/13)·(3, 4, 12) = (13, −16, 17) + (6, 8, 24) = (19, −8, 41).
  PortGeometry g;
  g.port_mm = V(10, -20, 5);
  g.instrument_length_mm = 26.0;
  V w;
  ASSERT_EQ(wrist_from_tip(g, V(13, -16, 17), w), PortStatus::kOk);
  expect_near(w, V(19, -8, 41), 1e-12);
}

TEST(PortProjection, InverseHandComputed) {
  // p_W = (19, −8, 41), b = (10, −20, 5): p_W − b = (9, 12, 36), ‖·‖ = 39.
  // p_R = p_W − (26/39)·(9, 12, 36) = (19, −8, 41) − (6, 8, 24) = (13, −16, 17).
  PortGeometry g;
  g.port_mm = V(10, -20, 5);
  g.instrument_length_mm = 26.0;
  V tip;
  ASSERT_EQ(tip_from_wrist(g, V(19, -8, 41), tip), PortStatus::kOk);
  expect_near(tip, V(13, -16, 17), 1e-12);
}

TEST(PortProjection, WristBeyondTargetOnRayFromPort) {
  // The geometry eq. 3 implies: port, tip, wrist collinear, in that order, ‖p_W − p_R‖ = δ.
  std::mt19937_64 rng(7);
  std::printf("seed 7\n");
  std::uniform_real_distribution<double> u(-200.0, 200.0);
  PortGeometry g;
  g.port_mm = V(5, -3, 40);
  g.instrument_length_mm = 180.0;
  for (int i = 0; i < 1000; ++i) {
    const V tip(u(rng), u(rng), u(rng));
    V w;
    ASSERT_EQ(wrist_from_tip(g, tip, w), PortStatus::kOk);
    EXPECT_NEAR((w - tip).norm(), 180.0, 1e-9);
    EXPECT_NEAR((w - g.port_mm).norm(), (tip - g.port_mm).norm() + 180.0, 1e-9);
    // Same direction from the port.
    EXPECT_NEAR((w - g.port_mm).normalized().dot((tip - g.port_mm).normalized()), 1.0, 1e-12);
    V back;
    ASSERT_EQ(tip_from_wrist(g, w, back), PortStatus::kOk);
    EXPECT_LT((back - tip).norm(), 1e-9);
  }
}

TEST(PortProjection, ZeroLengthInstrumentIsIdentity) {
  PortGeometry g;
  g.port_mm = V(1, 2, 3);
  V w;
  ASSERT_EQ(wrist_from_tip(g, V(4, 6, 3), w), PortStatus::kOk);
  expect_near(w, V(4, 6, 3), 0.0);
}

TEST(PortProjection, TargetAtPortIsDegenerate) {
  PortGeometry g;
  g.port_mm = V(1, 2, 3);
  g.instrument_length_mm = 100.0;
  g.min_port_distance_mm = 1e-3;
  const V sentinel(7, 7, 7);
  V w = sentinel;
  EXPECT_EQ(wrist_from_tip(g, V(1, 2, 3), w), PortStatus::kDegenerate);
  EXPECT_EQ(wrist_from_tip(g, V(1, 2, 3 + 0.5e-3), w), PortStatus::kDegenerate);
  EXPECT_EQ(w, sentinel);  // untouched on failure
  EXPECT_EQ(wrist_from_tip(g, V(1, 2, 3 + 2e-3), w), PortStatus::kOk);
  // 2 µm above the port: the wrist is 100 mm further up the same ray.
  expect_near(w, V(1, 2, 3 + 2e-3 + 100.0), 1e-9);
}

TEST(PortProjection, WristTooCloseToPortIsDegenerate) {
  // A wrist at distance ≤ δ from the port would need the tip at or behind the port.
  PortGeometry g;
  g.instrument_length_mm = 50.0;
  V tip = V::Constant(9.0);
  EXPECT_EQ(tip_from_wrist(g, V(0, 0, 50.0), tip), PortStatus::kDegenerate);
  EXPECT_EQ(tip_from_wrist(g, V(0, 30, 0), tip), PortStatus::kDegenerate);
  EXPECT_EQ(tip_from_wrist(g, V(0, 0, 0), tip), PortStatus::kDegenerate);
  EXPECT_EQ(tip, V::Constant(9.0));
  ASSERT_EQ(tip_from_wrist(g, V(0, 0, 60.0), tip), PortStatus::kOk);
  expect_near(tip, V(0, 0, 10.0), 1e-12);  // 60 − 50
}

TEST(PortProjection, InvalidInputRefused) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  PortGeometry g;
  g.instrument_length_mm = 10.0;
  V out = V::Zero();
  EXPECT_EQ(wrist_from_tip(g, V(nan, 0, 1), out), PortStatus::kInvalidInput);
  EXPECT_EQ(tip_from_wrist(g, V(0, std::numeric_limits<double>::infinity(), 1), out),
            PortStatus::kInvalidInput);
  g.instrument_length_mm = -1.0;
  EXPECT_EQ(wrist_from_tip(g, V(0, 0, 1), out), PortStatus::kInvalidInput);
  g.instrument_length_mm = 10.0;
  g.port_mm.x() = nan;
  EXPECT_EQ(wrist_from_tip(g, V(0, 0, 1), out), PortStatus::kInvalidInput);
  g.port_mm.x() = 0.0;
  g.min_port_distance_mm = -1.0;
  EXPECT_EQ(wrist_from_tip(g, V(0, 0, 1), out), PortStatus::kInvalidInput);
}

}  // namespace
}  // namespace sonoservo::fw
