#include <gtest/gtest.h>

#include <cstdio>

#include "board/board_loader.hpp"
#include "sonoservo/protocol/types.hpp"
#include "world/lockstep.hpp"
#include "world/world_geometry.hpp"

namespace sonoservo::world {
namespace {

fw::Board phantom() {
  fw::Board b;
  std::string err;
  EXPECT_TRUE(fw::load_board(SONOSERVO_BOARDS_DIR "/phantom_premium_1_5.yaml", b, err)) << err;
  return b;
}

TEST(Lockstep, ReachesAnImageTarget) {
  const fw::Board b = phantom();
  WorldOptions o;
  o.seed = 3;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  LockstepWorld w;
  std::string err;
  ASSERT_TRUE(w.init(b, o, err)) << err;
  const Eigen::Vector3d target = image_point_from_paper({48, 60, 95}, o.depth_axis);
  w.set_target(target);
  w.run_for(4.0);
  const Eigen::Vector3d tip = w.true_tip_image();
  std::printf("tip %.2f %.2f %.2f target %.2f %.2f %.2f tracked %llu of %llu\n", tip.x(), tip.y(),
              tip.z(), target.x(), target.y(), target.z(),
              static_cast<unsigned long long>(w.counters().tracked),
              static_cast<unsigned long long>(w.counters().volumes));
  EXPECT_LT((tip - target).norm(), 1.0);
  EXPECT_EQ(w.counters().goals_refused, 0U);
}

TEST(Lockstep, MarkerOutOfSightMakesTheTargetInvalidAndTheRobotHolds) {
  const fw::Board b = phantom();
  WorldOptions o;
  o.seed = 5;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  LockstepWorld w;
  std::string err;
  ASSERT_TRUE(w.init(b, o, err)) << err;
  w.run_for(0.5);
  ASSERT_GT(w.counters().tracked, 5U);
  w.set_instrument_visible(false);
  w.set_target(image_point_from_paper({30, 40, 60}, o.depth_axis));  // far away: must not go
  w.run_for(0.6);  // the filter coasts 5 volumes, then the goals are invalid
  const Eigen::Vector3d held = w.true_tip_image();
  w.run_for(1.0);
  EXPECT_LT((w.true_tip_image() - held).norm(), 0.05);
  EXPECT_EQ(w.mode(), static_cast<std::uint8_t>(protocol::Mode::kHolding));
  EXPECT_FALSE(w.samples().back().goal_valid);
  // Seen again: it resumes and gets there.
  w.set_instrument_visible(true);
  w.run_for(5.0);
  EXPECT_LT((w.true_tip_image() - image_point_from_paper({30, 40, 60}, o.depth_axis)).norm(), 1.0);
}

TEST(Lockstep, OnlinePortEstimateCorrectsTheControllersPort) {
  const fw::Board b = phantom();
  WorldOptions o;
  o.seed = 11;
  o.port_error_mm = {5.0, 0.0, 0.0};
  o.online_port = true;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  LockstepWorld w;
  std::string err;
  ASSERT_TRUE(w.init(b, o, err)) << err;
  EXPECT_NEAR((w.controller_port() - w.true_port()).norm(), 5.0, 1e-9);
  // Sweep the shaft about the port.
  const Eigen::Vector3d stops[] = {{28, 50, 95}, {48, 35, 95}, {48, 65, 70}, {40, 50, 60}};
  for (const auto& p : stops) {
    w.set_target(image_point_from_paper(p, o.depth_axis));
    w.run_for(2.5);
  }
  Eigen::Vector3d est;
  ASSERT_TRUE(w.port_estimate(est));
  std::printf("estimate error %.3f mm, controller's port error %.3f mm, %llu updates\n",
              (est - w.true_port()).norm(), (w.controller_port() - w.true_port()).norm(),
              static_cast<unsigned long long>(w.counters().port_updates));
  EXPECT_LT((est - w.true_port()).norm(), 1.0);
  EXPECT_LT((w.controller_port() - w.true_port()).norm(), 1.0);
  EXPECT_GE(w.counters().port_updates, 1U);
}

TEST(Lockstep, RefusesABoardWithoutAPort) {
  fw::Board b = phantom();
  b.port.enabled = false;
  LockstepWorld w;
  std::string err;
  EXPECT_FALSE(w.init(b, {}, err));
  EXPECT_NE(err.find("port"), std::string::npos) << err;
}

}  // namespace
}  // namespace sonoservo::world

#include "world/following.hpp"

namespace sonoservo::world {
namespace {

fw::Board arm5() {
  fw::Board b;
  std::string err;
  EXPECT_TRUE(fw::load_board(SONOSERVO_BOARDS_DIR "/arm5.yaml", b, err)) << err;
  return b;
}

TEST(Following, RobotProbeFollowsTheFreehandProbeWithinAMillimetre) {
  FollowingOptions o;
  o.duration_s = 20.0;
  o.seed = 1;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  const FollowingResult r = run_following(arm5(), o);
  ASSERT_TRUE(r.error.empty()) << r.error;
  std::printf("rms %.3f mean %.3f max %.3f mm, %zu of %zu frames visible, %llu refused\n", r.rms_mm,
              r.mean_mm, r.max_mm, r.visible_frames, r.frames,
              static_cast<unsigned long long>(r.goals_refused));
  EXPECT_EQ(r.visible_frames, r.frames);
  EXPECT_LT(r.rms_mm, 1.0);
  EXPECT_EQ(r.goals_refused, 0U);
}

TEST(Following, OccludedMarkerHoldsTheRobot) {
  FollowingOptions o;
  o.duration_s = 9.0;
  o.occlude_from_s = 4.0;
  o.occlude_to_s = 6.0;
  const FollowingResult r = run_following(arm5(), o);
  ASSERT_TRUE(r.error.empty()) << r.error;
  std::printf("moved %.3f mm while occluded; rms %.3f mm outside it\n", r.moved_while_occluded_mm,
              r.rms_mm);
  EXPECT_LT(r.visible_frames, r.frames);
  EXPECT_LT(r.moved_while_occluded_mm, 0.1);
  EXPECT_LT(r.rms_mm, 1.5);  // and it catches up afterwards
}

// EPT: the scan across the beam finds the chain's lateral bias (here the freehand probe's
// ultrasound calibration 1.5 mm off) and removes it; the bias along the beam stays (EPT cannot
// see it).
TEST(Following, EptScanCorrectsTheCalibrationBias) {
  FollowingOptions o;
  o.duration_s = 30.0;
  o.us_calibration_mm = 1.5;
  o.seed = 3;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  const FollowingResult plain = run_following(arm5(), o);
  o.ept = true;
  const FollowingResult ept = run_following(arm5(), o);
  ASSERT_TRUE(plain.error.empty() && ept.error.empty()) << plain.error << ept.error;
  ASSERT_TRUE(ept.ept_ok) << ept.ept_error;
  std::printf(
      "without EPT rms %.3f mean %.3f; with EPT rms %.3f mean %.3f mm; correction (%.2f, "
      "%.2f, %.2f) mm; the follower saw the %.1f s hold and started %zu scan(s)\n",
      plain.rms_mm, plain.mean_mm, ept.rms_mm, ept.mean_mm, ept.ept_correction_mm.x(),
      ept.ept_correction_mm.y(), ept.ept_correction_mm.z(), ept.ept_duration_s, ept.ept_scans);
  std::printf(
      "bias (lateral, elevation, axial): without (%.2f, %.2f, %.2f), with (%.2f, %.2f, "
      "%.2f) mm\n",
      plain.bias_mm.x(), plain.bias_mm.y(), plain.bias_mm.z(), ept.bias_mm.x(), ept.bias_mm.y(),
      ept.bias_mm.z());
  // The hold is seen, as in real time (EptFollower), and one scan suffices.
  EXPECT_EQ(ept.ept_scans, 1U);
  EXPECT_GT(ept.ept_correction_mm.norm(), 0.7);
  EXPECT_LT(ept.rms_mm, 0.9 * plain.rms_mm);
  EXPECT_EQ(ept.goals_refused, 0U);
}

// The marker lost in the middle of the scan: the scan is abandoned (its half-measured peak is
// not applied), the robot holds, and the follower scans again in the rest of the hold or says
// why it could not.
TEST(Following, EptScanInterruptedByAnOcclusionIsAbandoned) {
  FollowingOptions o;
  o.duration_s = 30.0;
  o.us_calibration_mm = 1.5;
  o.seed = 3;
  o.ept = true;
  o.occlude_from_s = o.ept_at_s + 4.0;
  o.occlude_to_s = o.ept_at_s + 5.0;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  const FollowingResult r = run_following(arm5(), o);
  ASSERT_TRUE(r.error.empty()) << r.error;
  std::printf("scans %zu, ok %d (%s), moved %.3f mm while occluded, rms %.3f mm\n", r.ept_scans,
              r.ept_ok ? 1 : 0, r.ept_error.c_str(), r.moved_while_occluded_mm, r.rms_mm);
  ASSERT_GE(r.ept_failures.size(), 1U);
  EXPECT_NE(r.ept_failures[0].find("marker"), std::string::npos) << r.ept_failures[0];
  for (const std::string& f : r.ept_failures) std::printf("abandoned: %s\n", f.c_str());
  if (r.ept_ok) {
    EXPECT_EQ(r.ept_scans, r.ept_failures.size() + 1);  // from a later, whole scan
  } else {
    EXPECT_FALSE(r.ept_error.empty());
    EXPECT_EQ(r.ept_scans, r.ept_failures.size());
  }
  EXPECT_LT(r.moved_while_occluded_mm, 0.1);
  EXPECT_EQ(r.goals_refused, 0U);
}

TEST(Following, RefusesAPortRobot) {
  fw::Board b;
  std::string err;
  ASSERT_TRUE(fw::load_board(SONOSERVO_BOARDS_DIR "/phantom_premium_1_5.yaml", b, err)) << err;
  EXPECT_FALSE(run_following(b, {}).error.empty());
}

}  // namespace
}  // namespace sonoservo::world
