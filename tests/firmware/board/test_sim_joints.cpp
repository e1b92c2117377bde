// Simulated joints: plant dynamics, friction, encoder, saturation, the emulated position loop,
// fault injection. Fixed time steps, bounded loops, no wall clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "board/board_loader.hpp"
#include "sim/sim_joints.hpp"

namespace sonoservo::fw {
namespace {

constexpr double kPi = 3.141592653589793;
constexpr std::int64_t kMs = 1'000'000;

SimJointsConfig one_joint(DriveMode mode, JointType type = JointType::kRevolute) {
  SimJointsConfig c;
  c.n_joints = 1;
  SimJoint& j = c.joint[0];
  j.type = type;
  j.mode = mode;
  j.p.inertia = 0.01;  // kg·m² (or kg)
  j.p.viscous = 0.0;
  j.p.coulomb = 0.0;
  j.p.stiction = 0.0;
  j.p.encoder_quantum = 0.0;
  j.p.effort_max = 100.0;
  j.p.position_loop_hz = 30.0;
  j.p.position_loop_damping = 1.0;
  return c;
}

void run(SimJoints& s, int cycles, std::int64_t dt_ns = kMs) {
  for (int k = 0; k < cycles; ++k) s.step(dt_ns);
}

TEST(SimJoints, PositionServoStepSettlesWithoutOvershoot) {
  SimJoints s(one_joint(DriveMode::kPosition));
  ASSERT_TRUE(s.command_position(0, 0.1));
  double peak = 0.0;
  int settled_at = -1;
  for (int k = 0; k < 500; ++k) {
    s.step(kMs);
    peak = std::max(peak, s.true_position(0));
    if (settled_at < 0 && std::abs(s.true_position(0) - 0.1) < 0.002) settled_at = k;
  }
  // Critically damped at 30 Hz (ω ≈ 188 rad/s): 2 % band after ≈ 5.8/ω ≈ 31 ms.
  EXPECT_GE(settled_at, 20);
  EXPECT_LE(settled_at, 45);
  EXPECT_LT(peak, 0.1 * 1.005);
  EXPECT_NEAR(s.true_position(0), 0.1, 1e-9);
  EXPECT_NEAR(s.read(0).position, 0.1, 1e-9);
  EXPECT_NEAR(s.true_velocity(0), 0.0, 1e-6);
}

TEST(SimJoints, PositionServoWithFrictionSettlesWithinFrictionBand) {
  SimJointsConfig c = one_joint(DriveMode::kPosition);
  c.joint[0].p.coulomb = 0.5;
  c.joint[0].p.stiction = 0.6;
  c.joint[0].p.viscous = 0.05;
  c.joint[0].p.position_loop_damping = 0.7;
  SimJoints s(c);
  s.command_position(0, -0.2);
  run(s, 1000);
  const double w = 2.0 * kPi * 30.0;
  const double kp = 0.01 * w * w;  // the emulated loop's stiffness [N·m/rad]
  EXPECT_LE(std::abs(s.true_position(0) + 0.2), 0.6 / kp + 1e-12);
  EXPECT_EQ(s.true_velocity(0), 0.0);  // stuck, not chattering
  const double q = s.true_position(0);
  run(s, 100);
  EXPECT_EQ(s.true_position(0), q);
}

TEST(SimJoints, PositionServoFollowsARampWithFeedforward) {
  SimJoints s(one_joint(DriveMode::kPosition));
  const double v = 0.5;  // rad/s
  for (int k = 1; k <= 400; ++k) {
    s.command_position(0, v * k * 1e-3, v);
    s.step(kMs);
  }
  // With velocity feedforward the PD's error on a ramp decays to zero; one cycle of lag
  // remains between command and state.
  EXPECT_NEAR(s.true_position(0), 0.2, 1e-3);
  EXPECT_NEAR(s.true_velocity(0), v, 5e-3);  // ripple from the 1 ms staircase reference
}

TEST(SimJoints, TorqueModeAcceleratesAsTauOverJ) {
  SimJoints s(one_joint(DriveMode::kTorque));
  ASSERT_TRUE(s.command_effort(0, 0.05));  // τ/J = 5 rad/s²
  run(s, 100);                             // 0.1 s
  EXPECT_NEAR(s.true_velocity(0), 0.5, 1e-9);
  EXPECT_NEAR(s.true_position(0), 0.5 * 5.0 * 0.01, 0.025 * 2e-3);  // ½at², Euler O(h)
  EXPECT_DOUBLE_EQ(s.read(0).effort, 0.05);
}

TEST(SimJoints, TorqueModeWithCoulombAndViscousFriction) {
  SimJointsConfig c = one_joint(DriveMode::kTorque);
  c.joint[0].p.coulomb = 0.01;
  c.joint[0].p.stiction = 0.01;
  SimJoints s(c);
  s.command_effort(0, 0.05);
  run(s, 100);
  EXPECT_NEAR(s.true_velocity(0), (0.05 - 0.01) / 0.01 * 0.1, 1e-9);  // (τ − f)/J · t

  // Viscous: v(t) = (τ − f)/b · (1 − e^(−bt/J)), terminal velocity (τ − f)/b.
  c.joint[0].p.viscous = 0.02;
  SimJoints v(c);
  v.command_effort(0, 0.05);
  run(v, 100);
  const double expect = (0.04 / 0.02) * (1.0 - std::exp(-0.02 * 0.1 / 0.01));
  EXPECT_NEAR(v.true_velocity(0), expect, 1e-3 * expect);
  run(v, 12000);  // 24 time constants J/b
  EXPECT_NEAR(v.true_velocity(0), 2.0, 1e-6);
}

TEST(SimJoints, PrismaticJointAcceleratesAsForceOverMass) {
  SimJointsConfig c = one_joint(DriveMode::kTorque, JointType::kPrismatic);
  c.joint[0].p.inertia = 2.0;  // kg
  SimJoints s(c);
  s.command_effort(0, 10.0);  // N → 5 m/s² = 5000 mm/s²
  run(s, 100);
  EXPECT_NEAR(s.true_velocity(0), 500.0, 1e-6);  // mm/s
  EXPECT_NEAR(s.true_position(0), 25.0, 0.05);   // mm
}

TEST(SimJoints, CoulombFrictionHoldsBelowBreakaway) {
  SimJointsConfig c = one_joint(DriveMode::kTorque);
  c.joint[0].p.coulomb = 0.015;
  c.joint[0].p.stiction = 0.02;
  SimJoints s(c);
  s.command_effort(0, 0.0199);
  run(s, 1000);
  EXPECT_EQ(s.true_position(0), 0.0);
  EXPECT_EQ(s.true_velocity(0), 0.0);
  s.command_effort(0, -0.0199);
  run(s, 1000);
  EXPECT_EQ(s.true_position(0), 0.0);

  // Above breakaway it moves, against the kinetic (Coulomb) level.
  s.command_effort(0, 0.021);
  run(s, 100);
  EXPECT_NEAR(s.true_velocity(0), (0.021 - 0.015) / 0.01 * 0.1, 1e-9);

  // Effort off: friction brings it to rest in (v·J/f) and it stays there, exactly.
  s.command_effort(0, 0.0);
  run(s, 100);
  EXPECT_EQ(s.true_velocity(0), 0.0);
  const double q = s.true_position(0);
  run(s, 100);
  EXPECT_EQ(s.true_position(0), q);

  // A load that the motor's effort under breakaway balances keeps it stuck too.
  s.set_disturbance(0, 0.03);
  s.command_effort(0, -0.015);
  run(s, 100);
  EXPECT_EQ(s.true_position(0), q);
}

TEST(SimJoints, EncoderQuantisesInStepsOfTwoPiOverCounts) {
  JointConfig jc;
  jc.encoder_counts_per_rev = 4096;
  jc.gear_ratio = 1.0;
  const double quantum = jc.encoder_step();
  ASSERT_NEAR(quantum, 2.0 * kPi / 4096.0, 1e-15);

  SimJointsConfig c = one_joint(DriveMode::kTorque);
  c.joint[0].p.encoder_quantum = quantum;
  SimJoints s(c);
  s.command_effort(0, 1e-4);  // slow: 0.01 rad/s² → a count every few ms at first
  std::set<long> counts;
  double prev = s.read(0).position;
  for (int k = 0; k < 2000; ++k) {
    s.step(kMs);
    const SimReading r = s.read(0);
    const double n = r.position / quantum;
    ASSERT_NEAR(n, std::round(n), 1e-9) << k;
    ASSERT_LE(std::abs(r.position - s.true_position(0)), quantum / 2 + 1e-12) << k;
    const double step = r.position - prev;
    ASSERT_TRUE(std::abs(step) < 1e-12 || std::abs(step - quantum) < 1e-12) << k;
    EXPECT_NEAR(r.velocity, step / 1e-3, 1e-9);  // velocity from the counts
    counts.insert(std::lround(n));
    prev = r.position;
  }
  // 0.5·0.01·2² = 0.02 rad = 13 counts: every one seen, none skipped.
  EXPECT_EQ(counts.size(), static_cast<std::size_t>(*counts.rbegin() - *counts.begin() + 1));
  EXPECT_GE(counts.size(), 13U);
}

TEST(SimJoints, EffortSaturates) {
  SimJointsConfig c = one_joint(DriveMode::kTorque);
  c.joint[0].p.effort_max = 0.1;
  SimJoints s(c);
  s.command_effort(0, 10.0);
  run(s, 10);
  EXPECT_DOUBLE_EQ(s.read(0).effort, 0.1);
  EXPECT_NEAR(s.true_velocity(0), 0.1 / 0.01 * 0.01, 1e-12);
  s.command_effort(0, -10.0);
  s.step(kMs);
  EXPECT_DOUBLE_EQ(s.read(0).effort, -0.1);

  // The position loop saturates as well: a large step becomes a constant-acceleration start.
  SimJointsConfig pc = one_joint(DriveMode::kPosition);
  pc.joint[0].p.effort_max = 0.1;
  SimJoints p(pc);
  p.command_position(0, 10.0);
  run(p, 10);
  EXPECT_DOUBLE_EQ(p.read(0).effort, 0.1);
  EXPECT_NEAR(p.true_velocity(0), 0.1, 1e-12);
}

TEST(SimJoints, CommandsOfTheWrongModeAreRefused) {
  SimJoints pos(one_joint(DriveMode::kPosition));
  EXPECT_FALSE(pos.command_effort(0, 1.0));
  EXPECT_TRUE(pos.command_position(0, 0.1));
  EXPECT_FALSE(pos.command_position(1, 0.1));  // no such joint
  EXPECT_FALSE(pos.command_position(0, std::nan("")));
  SimJoints tq(one_joint(DriveMode::kTorque));
  EXPECT_FALSE(tq.command_position(0, 1.0));
  EXPECT_TRUE(tq.command_effort(0, 0.0));
}

TEST(SimJoints, EndStopsHoldTheJoint) {
  SimJointsConfig c = one_joint(DriveMode::kTorque);
  c.joint[0].q_min = -0.5;
  c.joint[0].q_max = 0.5;
  SimJoints s(c);
  s.command_effort(0, 1.0);
  run(s, 500);
  EXPECT_EQ(s.true_position(0), 0.5);
  EXPECT_EQ(s.true_velocity(0), 0.0);
  s.command_effort(0, -1.0);
  run(s, 500);
  EXPECT_EQ(s.true_position(0), -0.5);
}

TEST(SimJoints, SubStepsDoNotDependOnTheCallPattern) {
  SimJoints a(one_joint(DriveMode::kPosition));
  SimJoints b(one_joint(DriveMode::kPosition));
  a.command_position(0, 0.3);
  b.command_position(0, 0.3);
  run(a, 1, 50 * kMs);  // one call of 50 ms = 500 sub-steps
  run(b, 50, kMs);      // 50 calls of 1 ms = 500 sub-steps of the same size
  EXPECT_NEAR(a.true_position(0), b.true_position(0), 1e-12);
  // An odd step is split evenly: 1.05 ms → 11 sub-steps.
  SimJoints c(one_joint(DriveMode::kTorque));
  c.command_effort(0, 0.05);
  c.step(1'050'000);
  EXPECT_NEAR(c.true_velocity(0), 5.0 * 1.05e-3, 1e-12);
  c.step(0);
  c.step(-5);
  EXPECT_NEAR(c.true_velocity(0), 5.0 * 1.05e-3, 1e-12);
}

TEST(SimJoints, FaultInjection) {
  SimJointsConfig c = one_joint(DriveMode::kTorque);
  c.n_joints = 2;
  c.joint[1] = c.joint[0];
  c.joint[0].p.coulomb = 0.001;
  SimJoints s(c);

  // Drive off: no effort, the joint coasts and friction stops it; the drive reports it.
  s.command_effort(0, 0.05);
  run(s, 100);
  s.set_fault(0, SimFault::kDriveOff);
  EXPECT_EQ(s.fault(0), SimFault::kDriveOff);
  run(s, 10);
  EXPECT_TRUE(s.read(0).fault);
  EXPECT_EQ(s.read(0).effort, 0.0);
  EXPECT_LT(s.true_velocity(0), 0.5);
  run(s, 10000);
  EXPECT_EQ(s.true_velocity(0), 0.0);
  EXPECT_FALSE(s.read(1).fault);

  // Frozen encoder: the joint moves, the reading does not, and nothing is reported.
  s.set_fault(1, SimFault::kEncoderFrozen);
  const double frozen = s.read(1).position;
  s.command_effort(1, 0.05);
  run(s, 100);
  EXPECT_GT(s.true_position(1), frozen + 0.01);
  EXPECT_EQ(s.read(1).position, frozen);
  EXPECT_EQ(s.read(1).velocity, 0.0);
  EXPECT_FALSE(s.read(1).fault);

  // Runaway: full effort whatever is commanded.
  s.set_fault(1, SimFault::kRunaway);
  s.command_effort(1, -0.05);
  run(s, 1);
  EXPECT_DOUBLE_EQ(s.read(1).effort, 100.0);
  EXPECT_FALSE(s.read(1).fault);

  // No heartbeat: the reading goes stale and the drive is marked not alive.
  s.set_fault(1, SimFault::kNone);
  s.reset(JointVector::Zero());
  s.command_effort(1, 0.05);
  run(s, 10);
  s.set_fault(1, SimFault::kNoHeartbeat);
  const SimReading before = s.read(1);
  run(s, 10);
  EXPECT_FALSE(s.read(1).alive);
  EXPECT_EQ(s.read(1).position, before.position);
  EXPECT_GT(s.true_position(1), before.position);

  // Cleared: fresh readings again.
  s.set_fault(1, SimFault::kNone);
  run(s, 1);
  EXPECT_TRUE(s.read(1).alive);
  EXPECT_EQ(s.read(1).position, s.true_position(1));
  EXPECT_FALSE(s.read(7).alive);  // no such joint
}

TEST(SimJoints, ResetPlacesJointsAtRest) {
  SimJointsConfig c = one_joint(DriveMode::kPosition);
  c.joint[0].q_min = -1.0;
  c.joint[0].q_max = 1.0;
  c.joint[0].p.encoder_quantum = 0.01;
  SimJoints s(c);
  JointVector q = JointVector::Zero();
  q(0) = 0.123;
  s.reset(q);
  EXPECT_EQ(s.true_position(0), 0.123);
  EXPECT_NEAR(s.read(0).position, 0.12, 1e-12);
  run(s, 100);  // the position drive holds where it was put
  EXPECT_NEAR(s.true_position(0), 0.123, 1e-12);
  q(0) = 5.0;
  s.reset(q);
  EXPECT_EQ(s.true_position(0), 1.0);  // clamped to the end stop
}

// The shipped boards' simulations servo to their view poses and hold there.
TEST(SimJoints, ShippedBoardsServoToTheirViewPose) {
  for (const char* name : {"sim3.yaml", "arm5.yaml"}) {
    Board b;
    std::string error;
    ASSERT_TRUE(load_board(std::string(SONOSERVO_BOARDS_DIR) + "/" + name, b, error)) << error;
    ASSERT_TRUE(b.has_sim);
    const SimJointsConfig cfg = sim_config_from_board(b);
    ASSERT_EQ(cfg.n_joints, b.n_joints);
    SimJoints s(cfg);
    s.reset(b.home);
    // A linear ramp from home to view at half the joints' velocity limits (no path planner
    // here: the slowest joint sets the duration).
    double duration_s = 0.0;
    for (std::size_t i = 0; i < b.n_joints; ++i) {
      const auto e = static_cast<Eigen::Index>(i);
      duration_s =
          std::max(duration_s, std::abs(b.view(e) - b.home(e)) / (0.5 * b.joints[i].velocity_max));
    }
    const int n = static_cast<int>(std::ceil(duration_s * 1000.0));
    ASSERT_LT(n, 20000) << name;
    for (int k = 1; k <= n + 1000; ++k) {
      const double a = std::min(1.0, static_cast<double>(k) / n);
      for (std::size_t i = 0; i < b.n_joints; ++i) {
        const auto e = static_cast<Eigen::Index>(i);
        const double v = k <= n ? (b.view(e) - b.home(e)) / duration_s : 0.0;
        ASSERT_TRUE(s.command_position(i, b.home(e) + a * (b.view(e) - b.home(e)), v));
      }
      s.step(b.period_ns);
      for (std::size_t i = 0; i < b.n_joints; ++i) {
        const auto e = static_cast<Eigen::Index>(i);
        const double ref = b.home(e) + a * (b.view(e) - b.home(e));
        ASSERT_LE(std::abs(s.read(i).position - ref), b.joints[i].following_error_max)
            << name << " joint " << i << " cycle " << k;
      }
    }
    for (std::size_t i = 0; i < b.n_joints; ++i) {
      // At rest the emulated drive loop sticks within stiction / kp of the setpoint.
      const SimJointParams& p = b.joints[i].sim;
      const double w = 2.0 * kPi * p.position_loop_hz;
      const double per_effort =
          b.joints[i].type == JointType::kPrismatic ? 1000.0 / p.inertia : 1.0 / p.inertia;
      const double kp = w * w / per_effort;
      const auto e = static_cast<Eigen::Index>(i);
      EXPECT_NEAR(s.read(i).position, b.view(e), p.stiction / kp + p.encoder_quantum)
          << name << " joint " << i;
    }
  }
}

// The PHANToM board's torque drives under the board's PD gains hold a step within the
// following-error limit (a minimal stand-in for the controller's joint loop).
TEST(SimJoints, PhantomTorqueDrivesUnderBoardPdGains) {
  Board b;
  std::string error;
  ASSERT_TRUE(load_board(std::string(SONOSERVO_BOARDS_DIR) + "/phantom_premium_1_5.yaml", b, error))
      << error;
  SimJoints s(sim_config_from_board(b));
  s.reset(b.home);
  JointVector target = b.home;
  target(1) += 0.01;  // a 0.01 rad step on the shoulder (~2 mm at the wrist)
  double peak_error = 0.0;
  for (int k = 0; k < 1000; ++k) {
    for (std::size_t i = 0; i < b.n_joints; ++i) {
      const SimReading r = s.read(i);
      const DriveGains& g = b.joints[i].gains;
      const auto e = static_cast<Eigen::Index>(i);
      const double effort = g.kp * (target(e) - r.position) - g.kd * r.velocity;
      ASSERT_TRUE(
          s.command_effort(i, std::clamp(effort, -b.joints[i].effort_max, b.joints[i].effort_max)));
    }
    s.step(b.period_ns);
    if (k > 200) peak_error = std::max(peak_error, std::abs(s.true_position(1) - target(1)));
  }
  // After 200 ms the step has settled to within friction / kp plus a few counts.
  EXPECT_LT(peak_error, b.joints[1].sim.stiction / b.joints[1].gains.kp +
                            3.0 * b.joints[1].sim.encoder_quantum);
  EXPECT_LT(std::abs(s.true_position(1) - target(1)), b.joints[1].following_error_max);
}

}  // namespace
}  // namespace sonoservo::fw
