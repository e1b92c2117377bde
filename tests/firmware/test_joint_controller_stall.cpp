// A stall of the control loop (the computer did not run it for tens of milliseconds) in the
// middle of a fast motion, on a simulated clock: the motion must resume without a step in its
// setpoint, so the drives' following error does not trip.
#include <gtest/gtest.h>

#include "control/joint_controller.hpp"
#include "joint_controller_rig.hpp"

namespace sonoservo::fw {
namespace {

using protocol::Mode;
using test::kMs;
using test::Rig;

constexpr std::int64_t kStall = 40 * kMs;

// One late cycle: the controller sees a gap of `gap` ns; the plant moves by `plant_ns`.
void late_cycle(Rig& r, std::int64_t gap, std::int64_t plant_ns) {
  r.t += gap;
  r.last_rx = r.t;
  r.ctl->step(r.t, static_cast<double>(gap) * 1e-9, r.last_rx, true);
  r.bus->advance(plant_ns);
}

// Largest |q_cmd − q_meas| over the joints, as a fraction of each joint's limit.
double worst_following_fraction(const Rig& r) {
  double worst = 0.0;
  for (std::size_t i = 0; i < r.board.n_joints; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const double e = std::abs(r.ctl->q_reference()[k] - r.ctl->q_measured()[k]);
    worst = std::max(worst, e / r.board.joints[i].following_error_max);
  }
  return worst;
}

// Follows a goal far away until the tool moves at close to the path's speed.
void get_up_to_speed(Rig& r, const Eigen::Vector3d& target) {
  r.follow();
  ASSERT_TRUE(r.goal(target).ok());
  r.cycles(400);
  ASSERT_EQ(r.ctl->faults(), 0U);
}

TEST(LoopStall, PositionDrivesResumeFromTheHeldSetpointWithoutAFollowingError) {
  Rig r("sim3");
  const Eigen::Vector3d target{-40.0, 40.0, 150.0};
  get_up_to_speed(r, target);
  // Meaningful only if the whole gap at this speed would put the setpoint beyond the limit.
  const JointVector q_prev_cycle = r.ctl->q_reference();
  r.cycle();
  const JointVector per_cycle = r.ctl->q_reference() - q_prev_cycle;
  const double jump_if_unbounded = (per_cycle.head(r.board.n_joints).cwiseAbs() *
                                    (static_cast<double>(kStall) / static_cast<double>(kMs)))
                                       .maxCoeff();
  ASSERT_GT(jump_if_unbounded, 2.0) << "the motion is too slow for the stall to matter";

  const JointVector q0 = r.ctl->q_reference();
  late_cycle(r, kStall, kStall);  // the drives stood at the last setpoint for the whole gap
  const JointVector step = r.ctl->q_reference() - q0;
  // The setpoint moved by at most kMaxStepPeriods cycles' worth, not by the 40 ms gap.
  EXPECT_LT(step.head(r.board.n_joints).cwiseAbs().maxCoeff(),
            per_cycle.head(r.board.n_joints).cwiseAbs().maxCoeff() *
                    static_cast<double>(JointController::kMaxStepPeriods) +
                1e-6);
  EXPECT_EQ(r.ctl->faults(), 0U);
  EXPECT_LT(worst_following_fraction(r), 0.5);
  EXPECT_EQ(r.ctl->late_steps(), 1U);
  EXPECT_EQ(r.ctl->late_time_ns(), kStall - JointController::kMaxStepPeriods * r.board.period_ns);

  for (int i = 0; i < 3000; ++i) {
    if (i % 40 == 0) {  // goals keep coming, or the goal watchdog holds the robot
      ASSERT_TRUE(r.goal(target).ok()) << i;
    }
    r.cycle();
    ASSERT_EQ(r.ctl->faults(), 0U) << "cycle " << i << " after the stall";
  }
  EXPECT_EQ(r.ctl->mode(), Mode::kFollowing);
  EXPECT_LT((r.ctl->tip_mm() - target).norm(), 0.5);
}

TEST(LoopStall, CyclesWithinTheBoundAreNotStretched) {
  Rig r("sim3");
  get_up_to_speed(r, {-40.0, 40.0, 150.0});
  r.cycle(JointController::kMaxStepPeriods * r.board.period_ns);  // late, but within the bound
  EXPECT_EQ(r.ctl->late_steps(), 0U);
  EXPECT_EQ(JointController::bounded_step_ns(5 * kMs, kMs), 2 * kMs);
  EXPECT_EQ(JointController::bounded_step_ns(kMs + 1, kMs), kMs + 1);
  EXPECT_EQ(JointController::bounded_step_ns(7 * kMs, 0), 7 * kMs);  // no period: unbounded
}

TEST(LoopStall, TorqueDrivesOnRealBusesTakeTheWholeGap) {
  // Torque drives keep the last effort through the stall and move: the controller's motion
  // takes the whole gap so that the setpoint stays where the joints went.
  Rig r("phantom_premium_1_5");
  r.follow();
  ASSERT_TRUE(r.goal(r.ctl->tip_mm() + Eigen::Vector3d(10.0, 5.0, -8.0)).ok());
  r.cycles(100);
  const JointVector q_prev = r.ctl->q_reference();
  r.cycle();
  const double per_cycle = (r.ctl->q_reference() - q_prev).head(r.board.n_joints).norm();
  ASSERT_GT(per_cycle, 0.0);
  const JointVector q0 = r.ctl->q_reference();
  late_cycle(r, 10 * kMs, 10 * kMs);
  EXPECT_EQ(r.ctl->late_steps(), 0U);
  EXPECT_EQ(r.ctl->faults(), 0U);
  // The setpoint went on by about the gap's ten cycles (the path is still accelerating), not by
  // the bound's two.
  const double step = (r.ctl->q_reference() - q0).head(r.board.n_joints).norm();
  EXPECT_GT(step, 6.0 * per_cycle);
  EXPECT_LT(step, 16.0 * per_cycle);
}

TEST(LoopStall, ABoardWithAVelocityDriveIsNotBounded) {
  // A velocity drive keeps its last velocity through a stall: only all-position boards hold.
  Rig r("sim3", [](Board& b) { b.joints[1].drive_mode = DriveMode::kVelocity; });
  late_cycle(r, kStall, kStall);
  EXPECT_EQ(r.ctl->late_steps(), 0U);
  Rig p("sim3");
  late_cycle(p, kStall, kStall);
  EXPECT_EQ(p.ctl->late_steps(), 1U);
}

TEST(LoopStall, SimulatedTorqueDrivesStretchTimeWithThePlant) {
  // The controller process's own simulated plant (CtlLoop): controller and plant both take the
  // bounded step, so the stall is as if it had not happened.
  Rig r("phantom_premium_1_5");
  r.ctl->bound_every_step();
  r.follow();
  const Eigen::Vector3d target = r.ctl->tip_mm() + Eigen::Vector3d(15.0, 8.0, -10.0);
  ASSERT_TRUE(r.goal(target).ok());
  r.cycles(150);
  for (int k = 0; k < 5; ++k) {
    late_cycle(r, kStall, JointController::bounded_step_ns(kStall, r.board.period_ns));
    EXPECT_EQ(r.ctl->faults(), 0U) << "stall " << k;
    EXPECT_LT(worst_following_fraction(r), 0.5) << "stall " << k;
    r.cycles(50);
  }
  EXPECT_EQ(r.ctl->late_steps(), 5U);
  for (int i = 0; i < 4000; ++i) {
    if (i % 500 == 0) {
      ASSERT_TRUE(r.goal(target).ok()) << i;
    }
    r.cycle();
  }
  EXPECT_EQ(r.ctl->faults(), 0U);
  EXPECT_LT((r.ctl->tip_mm() - target).norm(), 0.5);
}

}  // namespace
}  // namespace sonoservo::fw
