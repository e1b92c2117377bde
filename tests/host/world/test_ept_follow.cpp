// EptFollower: the streaming follower's EPT loop (world/ept_follow.hpp) on a simulated clock.
// The robot is ideal here (the tip is where the last goal sent put it); the freehand probe's
// beam is offset from the chain's goal by a known lateral bias, which the scan must find.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "world/ept_follow.hpp"

namespace {

using sonoservo::world::BeamOptions;
using sonoservo::world::EptFollower;
using sonoservo::world::EptFollowOptions;
using Phase = EptFollower::Phase;

constexpr std::uint64_t kSeed = 31;

struct Rig {
  EptFollowOptions opt;
  EptFollower ept{opt};
  std::mt19937_64 rng{kSeed};
  std::normal_distribution<double> goal_noise{0.0, 0.6};  // the chain's goal noise [mm]
  BeamOptions beam;
  Eigen::Vector3d goal0{10.0, -20.0, 150.0};
  Eigen::Vector3d bias{0.8, -0.6, 0.0};  // the beam axis is here relative to the goal
  Eigen::Vector3d tip = goal0;
  bool sensor = true;
  double t = 0.0;

  // 20 Hz goals and 100 Hz energy readings for `s` seconds, the probe moving at `v` [mm/s].
  void run(double s, const Eigen::Vector3d& v = Eigen::Vector3d::Zero()) {
    const double end = t + s;
    int k = 0;
    while (t < end) {
      t += 0.01;
      const Eigen::Vector3d p = goal0 + v * t;
      if (sensor) {
        Eigen::Isometry3d T_B_F = Eigen::Isometry3d::Identity();
        T_B_F.translation() = p + bias - Eigen::Vector3d(0, 0, 100);
        ept.on_energy(t, sonoservo::world::received_energy(T_B_F, tip, beam, rng), tip);
      }
      if (++k % 5 == 0) {
        Eigen::Isometry3d T_goal = Eigen::Isometry3d::Identity();
        T_goal.translation() = p + Eigen::Vector3d(goal_noise(rng), goal_noise(rng), 0.0);
        tip = ept.on_goal(t, T_goal, p);  // the filtered goal: without the noise
      }
    }
  }
};

}  // namespace

TEST(EptFollower, ScansWhenTheProbeIsStillAndFindsTheBias) {
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  Rig r;
  r.run(0.5);
  EXPECT_EQ(r.ept.phase(), Phase::kWaiting);  // not still for a second yet
  r.run(1.0);
  EXPECT_EQ(r.ept.phase(), Phase::kScanning);
  EXPECT_GT((r.tip - r.goal0).norm(), 0.5);  // the scan moves the robot across the beam
  r.run(12.0);
  ASSERT_EQ(r.ept.phase(), Phase::kDone) << r.ept.last_failure();
  EXPECT_EQ(r.ept.scans_started(), 1u);
  EXPECT_GT(r.ept.readings(), 900u);
  EXPECT_NEAR(r.ept.result().correction_mm.x(), r.bias.x(), 0.3);
  EXPECT_NEAR(r.ept.result().correction_mm.y(), r.bias.y(), 0.3);
  // Every later goal carries the correction.
  r.run(0.3);
  EXPECT_LT((r.tip - (r.goal0 + r.ept.result().correction_mm)).norm(), 1e-9);
}

TEST(EptFollower, AMovingProbeOrNoSensorStartsNoScan) {
  Rig moving;
  moving.run(10.0, Eigen::Vector3d(4.0, 0.0, 0.0));  // the figure of eight's slowest: ~4 mm/s
  EXPECT_EQ(moving.ept.phase(), Phase::kWaiting);
  EXPECT_EQ(moving.ept.scans_started(), 0u);
  Rig deaf;
  deaf.sensor = false;
  deaf.run(5.0);
  EXPECT_EQ(deaf.ept.phase(), Phase::kWaiting);
  EXPECT_EQ(deaf.ept.scans_started(), 0u);
  EXPECT_LT((deaf.tip - deaf.goal0).norm(), 1e-9);  // goals pass through untouched
}

TEST(EptFollower, AProbeMovedOrLostDuringTheScanAbandonsItThenGivesUp) {
  Rig r;
  r.run(2.0);
  ASSERT_EQ(r.ept.phase(), Phase::kScanning);
  r.goal0 += Eigen::Vector3d(5.0, 0.0, 0.0);  // the technician moves on
  r.run(1.0);
  EXPECT_EQ(r.ept.scans_abandoned(), 1u);
  EXPECT_NE(r.ept.last_failure().find("moved"), std::string::npos) << r.ept.last_failure();
  EXPECT_EQ(r.ept.phase(), Phase::kWaiting);
  r.run(2.0);
  ASSERT_EQ(r.ept.phase(), Phase::kScanning);
  r.ept.on_lost(r.t);
  EXPECT_EQ(r.ept.scans_abandoned(), 2u);
  EXPECT_NE(r.ept.last_failure().find("lost"), std::string::npos) << r.ept.last_failure();
  r.run(2.0);
  ASSERT_EQ(r.ept.phase(), Phase::kScanning);
  r.ept.on_lost(r.t);
  EXPECT_EQ(r.ept.phase(), Phase::kGaveUp);
  r.run(3.0);
  EXPECT_EQ(r.ept.scans_started(), 3u);
  EXPECT_LT((r.tip - r.goal0).norm(), 1e-9);  // no offsets, no correction
}

TEST(EptFollower, NonFiniteInputIsIgnored) {
  Rig r;
  r.run(1.5);
  ASSERT_EQ(r.ept.phase(), Phase::kScanning);
  const std::uint64_t before = r.ept.readings();
  r.ept.on_energy(r.t, std::nan(""), r.tip);
  r.ept.on_energy(r.t, 1.0, Eigen::Vector3d::Constant(std::nan("")));
  EXPECT_EQ(r.ept.readings(), before);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad(0, 3) = std::nan("");
  const Eigen::Vector3d g(1, 2, 3);
  EXPECT_EQ(r.ept.on_goal(r.t, bad, g), g);
  EXPECT_EQ(r.ept.phase(), Phase::kScanning);
}
