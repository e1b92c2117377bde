// The temporal filter (pose_filter.hpp) on synthetic detections, simulated time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "detect/pose_filter.hpp"
#include "tracking/instrument_frame.hpp"

namespace sonoservo::detect {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Detection detection(double theta_rad, double t_mm, bool ok = true,
                    const Eigen::Vector3d& axis = Eigen::Vector3d(1, 0, 0.5)) {
  Detection d;
  d.status = ok ? DetectStatus::kOk : DetectStatus::kRidgeCount;
  d.frame = tracking::frame_a_from_line(
      Eigen::Vector3d(50, 50, 50), axis.normalized(),
      tracking::ImageBox::from_grid({100, 100, 100}, Eigen::Vector3d::Ones(), 2));
  d.marker.status = tracking::MarkerPoseStatus::kOk;
  d.marker.theta_rad = tracking::wrap_two_pi(theta_rad);
  d.marker.t_mm = t_mm;
  d.pose.confidence = 0.8;
  return d;
}

TEST(PoseFilter, LocksAfterTwoAndSmoothsNoise) {
  const std::uint64_t seed = 9;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 3.0 * kDeg);  // values only feed an RMS bound
  PoseFilter f;
  EXPECT_FALSE(f.update(detection(1.0, 10.0), 0.0).valid);
  EXPECT_TRUE(f.update(detection(1.0, 10.0), 0.04).valid);
  f.reset();
  double se_raw = 0, se_filt = 0;
  int n = 0;
  for (int i = 0; i < 400; ++i) {
    const double truth = 0.5 + 0.6 * i * 0.04;  // 0.6 rad/s, through 2π
    const double meas = truth + noise(rng);
    const FilteredPose p = f.update(detection(meas, 20.0), i * 0.04);
    if (i < 50) continue;  // settle
    ASSERT_TRUE(p.valid) << i;
    const double e = tracking::angle_difference_rad(p.theta_rad, tracking::wrap_two_pi(truth));
    const double r = tracking::angle_difference_rad(meas, truth);
    se_filt += e * e;
    se_raw += r * r;
    ++n;
  }
  const double raw = std::sqrt(se_raw / n) / kDeg, filt = std::sqrt(se_filt / n) / kDeg;
  std::printf("theta RMS raw %.2f deg, filtered %.2f deg\n", raw, filt);
  EXPECT_LT(filt, 0.8 * raw);
  // The rate is estimated (noisily: β·residual/Δt per volume).
  EXPECT_NEAR(f.update(detection(0.0, 20.0, false), 16.04).theta_rate_rad_s, 0.6, 0.25);
}

TEST(PoseFilter, GatesAWrongRidgeAndReacquiresARealJump) {
  PoseFilter f;
  for (int i = 0; i < 5; ++i) (void)f.update(detection(1.0, 10.0), i * 0.04);
  // One detection 60° off (noise taken for a ridge): refused, the estimate holds.
  FilteredPose p = f.update(detection(1.0 + 60 * kDeg, 10.0), 0.20);
  EXPECT_EQ(p.event, FilterEvent::kGated);
  EXPECT_TRUE(p.valid);
  EXPECT_NEAR(p.theta_rad, 1.0, 0.01);
  p = f.update(detection(1.0, 10.0), 0.24);
  EXPECT_EQ(p.event, FilterEvent::kAccepted);
  // A real jump (the instrument turned by hand): three agreeing refusals re-initialise.
  (void)f.update(detection(3.0, 10.0), 0.28);
  (void)f.update(detection(3.0, 10.0), 0.32);
  p = f.update(detection(3.0, 10.0), 0.36);
  EXPECT_EQ(p.event, FilterEvent::kInitialised);
  EXPECT_FALSE(p.valid);  // not locked yet
  p = f.update(detection(3.0, 10.0), 0.40);
  EXPECT_TRUE(p.valid);
  EXPECT_NEAR(p.theta_rad, 3.0, 1e-9);
  EXPECT_EQ(f.counters().gated, 4U);  // the 60° outlier and the three of the jump
  EXPECT_EQ(f.counters().initialised, 2U);
}

TEST(PoseFilter, CoastsThenLosesLock) {
  PoseFilterOptions o;
  o.max_coast = 3;
  PoseFilter f(o);
  for (int i = 0; i < 4; ++i) (void)f.update(detection(2.0, 5.0), i * 0.04);
  for (int i = 0; i < 3; ++i) {
    const FilteredPose p = f.update(detection(0, 0, false), 0.16 + i * 0.04);
    EXPECT_EQ(p.event, FilterEvent::kCoasted);
    EXPECT_TRUE(p.valid);  // pose from this volume's frame A and the prediction
    EXPECT_TRUE(p.pose.ok);
  }
  const FilteredPose lost = f.update(detection(0, 0, false), 0.28);
  EXPECT_EQ(lost.event, FilterEvent::kLost);
  EXPECT_FALSE(lost.valid);
  EXPECT_FALSE(f.update(detection(2.0, 5.0), 0.32).valid);  // re-initialised, not locked yet
}

TEST(PoseFilter, AWrongShaftNeverMovesThePose) {
  PoseFilter f;
  for (int i = 0; i < 4; ++i) (void)f.update(detection(2.0, 5.0), i * 0.04);
  const FilteredPose good = f.update(detection(2.0, 5.0), 0.16);
  ASSERT_TRUE(good.valid);
  // A failed volume whose shaft line is a different structure (60° off): the pose keeps the
  // last accepted shaft while coasting.
  const Eigen::Vector3d wrong(0.2, 1, 0.5);
  FilteredPose p = f.update(detection(0, 0, false, wrong), 0.20);
  EXPECT_EQ(p.event, FilterEvent::kCoasted);
  ASSERT_TRUE(p.valid);
  EXPECT_LT((p.pose.tip_mm - good.pose.tip_mm).norm(), 1e-6);
  EXPECT_NEAR(p.pose.axis.dot(good.pose.axis), 1.0, 1e-9);
  // An "ok" detection on that wrong shaft is refused by the shaft gate.
  p = f.update(detection(2.0, 5.0, true, wrong), 0.24);
  EXPECT_EQ(p.event, FilterEvent::kGated);
  EXPECT_LT((p.pose.tip_mm - good.pose.tip_mm).norm(), 1e-6);
}

TEST(PoseFilter, WrapsAroundTheTurnAndSurvivesTimeGoingBack) {
  PoseFilter f;
  (void)f.update(detection(2 * std::numbers::pi - 0.01, 1.0), 0.0);
  FilteredPose p = f.update(detection(0.01, 1.0), 0.04);
  EXPECT_EQ(p.event, FilterEvent::kAccepted);
  EXPECT_TRUE(p.theta_rad < 0.02 || p.theta_rad > 2 * std::numbers::pi - 0.02);
  p = f.update(detection(0.01, 1.0), -5.0);  // clock jumped back: no prediction, no crash
  EXPECT_TRUE(std::isfinite(p.theta_rad));
  EXPECT_TRUE(p.valid);
}

}  // namespace
}  // namespace sonoservo::detect
