// The probe-following pieces shared by the lock-step run and `sim world --scene following` /
// `track follow` (host/src/world/probe_follow.hpp): the chain read from a frame graph equals the
// report's product, a robot at T_GOAL puts its probe where the freehand one says, the α-β filter
// converges on a ramp and leads it, the simulated tracker's fit is as noisy as its points, and
// the EPT scan finds the beam's axis.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "calib/frame_graph.hpp"
#include "world/probe_follow.hpp"

namespace {

using sonoservo::host::calib::FrameGraph;
using sonoservo::host::calib::Transform;
using namespace sonoservo::world;

Iso random_iso(std::mt19937_64& rng, double scale_mm) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Iso T = Iso::Identity();
  T.linear() = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng)) * scale_mm;
  return T;
}

void add(FrameGraph& g, const char* from, const char* to, const Iso& T) {
  Transform t;
  t.from = from;
  t.to = to;
  t.to_from = T;
  std::string error;
  ASSERT_TRUE(g.set(t, error)) << error;
}

TEST(ProbeFollow, ChainFromTheFrameGraphIsTheReportsProduct) {
  const std::uint64_t seed = 0xF011'0001;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const Iso T_E_T = random_iso(rng, 200.0);
  const Iso T_M_F = random_iso(rng, 200.0);
  const Iso T_F_R = random_iso(rng, 200.0);
  const Iso T_T_R = random_iso(rng, 200.0);
  const Iso T_B_E = random_iso(rng, 500.0);
  const Iso T_T_M = random_iso(rng, 300.0);
  FrameGraph g;
  add(g, "Tracker", "EndEffector", T_E_T);
  add(g, "FreehandProbe", "FreehandMarker", T_M_F);
  add(g, "RobotProbeGoal", "FreehandProbe", T_F_R);
  add(g, "RobotProbe", "Tracker", T_T_R);
  FollowChain c;
  std::string error;
  ASSERT_TRUE(follow_chain_from_graph(g, c, error)) << error;
  const Eigen::Matrix4d expected = T_B_E.matrix() * T_E_T.matrix() * T_T_M.matrix() *
                                   T_M_F.matrix() * T_F_R.matrix() *
                                   (T_E_T * T_T_R).inverse().matrix();
  const Iso G = goal_pose(T_B_E, c, T_T_M);
  EXPECT_LT((G.matrix() - expected).norm(), 1e-9);
  // An end effector at T_GOAL holds its probe (T_ET · T_TR) where the freehand probe wants it.
  const Eigen::Vector3d probe_at_goal = G * (T_E_T * T_T_R).translation();
  const Eigen::Vector3d wanted = (T_B_E * T_E_T * T_T_M * T_M_F * T_F_R).translation();
  EXPECT_LT((probe_at_goal - wanted).norm(), 1e-9);
}

TEST(ProbeFollow, MissingCalibrationIsNamed) {
  FrameGraph g;
  add(g, "Tracker", "EndEffector", Iso::Identity());
  add(g, "FreehandProbe", "FreehandMarker", Iso::Identity());
  add(g, "RobotProbe", "Tracker", Iso::Identity());
  FollowChain c;
  std::string error;
  EXPECT_FALSE(follow_chain_from_graph(g, c, error));
  EXPECT_NE(error.find("RobotProbeGoal"), std::string::npos) << error;
}

TEST(ProbeFollow, GoalFilterConvergesOnARampAndLeadsIt) {
  GoalFilter f(0.35, 0.05, 0.2);
  const Eigen::Vector3d v(10.0, -5.0, 2.0);  // mm/s
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  const double dt = 0.05;
  for (int k = 0; k < 400; ++k) out = f.update(v * (dt * k), dt);
  const Eigen::Vector3d last = v * (dt * 399);
  EXPECT_LT((f.velocity() - v).norm(), 0.05);
  EXPECT_LT((out - (last + 0.2 * v)).norm(), 0.05);  // led by 0.2 s
  f.reset();
  EXPECT_LT((f.update(Eigen::Vector3d(1, 2, 3), dt) - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
}

// A late tracker thread: frames 1 ms apart among the 50 ms ones, each with 1 mm of noise. The
// velocity estimate, and with it the led goal, must not jump.
TEST(ProbeFollow, GoalFilterIgnoresTheNoiseOfBunchedFrames) {
  GoalFilter f(0.35, 0.05, 0.15);
  const Eigen::Vector3d v(10.0, 0.0, 0.0);  // mm/s
  double t = 0.0;
  for (int k = 0; k < 200; ++k, t += 0.05) f.update(v * t, 0.05);
  const Eigen::Vector3d noise(0.0, 1.0, -1.0);  // mm
  Eigen::Vector3d worst = Eigen::Vector3d::Zero();
  for (int k = 0; k < 20; ++k) {
    const double dt = k % 2 == 0 ? 0.001 : 0.049;
    t += dt;
    const Eigen::Vector3d out = f.update(v * t + (k % 4 == 0 ? noise : -noise), dt);
    const Eigen::Vector3d err = out - (v * t + 0.15 * v);
    if (err.norm() > worst.norm()) worst = err;
  }
  std::printf("worst led-goal error with bunched frames: %.2f mm; speed %.1f mm/s\n", worst.norm(),
              f.velocity().norm());
  // With the unguarded gain β/dt = 50 /s a 2 mm residual adds 100 mm/s, 15 mm to the lead.
  EXPECT_LT(worst.norm(), 4.0);
  EXPECT_LT(f.velocity().norm(), 60.0);
  // A velocity beyond the clamp is held at it (a jump of 10 m between two frames).
  GoalFilter g(0.35, 0.5, 0.1, 0.02, 100.0);
  g.update(Eigen::Vector3d::Zero(), 0.05);
  g.update(Eigen::Vector3d(10'000.0, 0.0, 0.0), 0.05);
  EXPECT_NEAR(g.velocity().norm(), 100.0, 1e-9);
}

TEST(ProbeFollow, SimulatedTrackerFitIsAsNoisyAsItsPoints) {
  FollowingOptions o;
  const FollowingScene scene = make_following_scene(Iso::Identity(), o);
  const Iso T_T_M = scene.marker_in_tracker(Iso::Identity(), 0.0);
  EXPECT_TRUE(FollowingScene::in_view(T_T_M));
  const std::uint64_t seed = 0xF011'0002;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  double sq = 0.0;
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    Iso m;
    ASSERT_TRUE(measure_marker(scene, T_T_M, 0.23, rng, m));
    sq += (m.translation() - T_T_M.translation()).squaredNorm();
  }
  // The centroid of 4 points at 0.23 mm RMS: about 0.23/2 mm RMS.
  const double rms = std::sqrt(sq / n);
  EXPECT_GT(rms, 0.08);
  EXPECT_LT(rms, 0.16);
  // Moved behind the camera, the marker is out of view.
  Iso behind = T_T_M;
  behind.translation().z() = -100.0;
  EXPECT_FALSE(FollowingScene::in_view(behind));
}

// The scan alone: a probe exactly where it is sent, 0.3 mm and −0.5 mm off the beam axis; the
// correction brings it back, and a beam outside the scan's range is a clear failure.
TEST(ProbeFollow, EptScanFindsTheBeamAxis) {
  const std::uint64_t seed = 0xF011'0003;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const Iso F = Iso::Identity();  // beam along z through the origin
  const auto run = [&](const Eigen::Vector3d& origin) {
    EptScan s({}, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), origin);
    for (int i = 0; i * 0.01 < s.duration_s(); ++i) {
      const double t = i * 0.01;
      const Eigen::Vector3d tip = origin + s.offset(t);
      s.add_goal(origin);
      s.add_reading(t, received_energy(F, tip, {}, rng), tip);
    }
    return s.result();
  };
  const EptScan::Result r = run({0.3, -0.5, 100.0});
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_NEAR(r.correction_mm.x(), -0.3, 0.1);
  EXPECT_NEAR(r.correction_mm.y(), 0.5, 0.1);
  EXPECT_NEAR(r.correction_mm.z(), 0.0, 1e-9);
  const EptScan::Result far = run({9.0, 0.0, 100.0});  // the peak beyond −4 mm
  EXPECT_FALSE(far.ok);
  EXPECT_NE(far.error.find("first axis"), std::string::npos) << far.error;
}

}  // namespace
