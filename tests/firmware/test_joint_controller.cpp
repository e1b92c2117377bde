// The joint controller on real board files and the simulated joints, on a simulated clock.
#include "control/joint_controller.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "board/board_loader.hpp"
#include "bus/sim_bus.hpp"
#include "kinematics/factory.hpp"

namespace sonoservo::fw {
namespace {

using protocol::CommandCode;
using protocol::FaultCode;
using protocol::Mode;
using protocol::Reason;
constexpr std::int64_t kMs = 1'000'000;

struct Rig {
  explicit Rig(const char* board_name) {
    std::string err;
    const bool ok =
        load_board(std::string(SONOSERVO_BOARDS_DIR) + "/" + board_name + ".yaml", board, err);
    EXPECT_TRUE(ok) << err;
    kin = make_kinematics(board.kinematics, storage);
    EXPECT_NE(kin, nullptr);
    bus = std::make_unique<SimBus>(board, board.home);
    ctl = std::make_unique<JointController>(board, *kin, *bus);
  }
  Outcome cmd(CommandCode c) {
    protocol::Command m;
    m.code = c;
    return ctl->on_command(m, t);
  }
  Outcome goal(const Eigen::Vector3d& p, bool valid = true) {
    protocol::Goal g;
    g.goal_id = ++goal_id;
    g.target_valid = valid;
    g.position_mm = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                     static_cast<float>(p.z())};
    return ctl->on_goal(g, t);
  }
  // One cycle of dt; the host is alive unless `silent`.
  void cycle(std::int64_t dt = kMs, bool silent = false) {
    t += dt;
    if (!silent) last_rx = t;
    ctl->step(t, static_cast<double>(dt) * 1e-9, last_rx, false);
    bus->advance(dt);
  }
  void cycles(int n, bool silent = false) {
    for (int i = 0; i < n; ++i) cycle(kMs, silent);
  }
  void follow() {
    ASSERT_TRUE(cmd(CommandCode::kStartup).ok());
    cycles(30);
    ASSERT_EQ(ctl->mode(), Mode::kIdle);
    ASSERT_TRUE(cmd(CommandCode::kFollow).ok());
    cycle();
    ASSERT_EQ(ctl->mode(), Mode::kFollowing);
  }

  Board board;
  KinematicsStorage storage;
  const Kinematics* kin = nullptr;
  std::unique_ptr<SimBus> bus;
  std::unique_ptr<JointController> ctl;
  std::int64_t t = 1000 * kMs;
  std::int64_t last_rx = t;
  std::uint32_t goal_id = 0;
};

TEST(JointController, StartsOffEnablesAndRefusesIllegalCommandsWithoutMoving) {
  Rig r("sim3");
  const JointVector q0 = r.ctl->q_measured();
  EXPECT_EQ(r.cmd(CommandCode::kFollow).reason, Reason::kIllegalInState);
  EXPECT_EQ(r.cmd(CommandCode::kHome).reason, Reason::kIllegalInState);
  ASSERT_TRUE(r.cmd(CommandCode::kStartup).ok());
  EXPECT_EQ(r.ctl->mode(), Mode::kEnabling);
  EXPECT_EQ(r.cmd(CommandCode::kHome).reason, Reason::kBusy);
  r.cycles(30);
  EXPECT_EQ(r.ctl->mode(), Mode::kIdle);
  EXPECT_LT((r.ctl->q_measured() - q0).norm(), 1e-2);
}

TEST(JointController, FollowsGoalsUnderPeriodJitterWithoutFaults) {
  Rig r("sim3");
  r.follow();
  const unsigned seed = 77;
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::int64_t> jitter(300'000, 2'000'000);  // 0.3 … 2 ms cycles
  const Eigen::Vector3d target{30.0, -20.0, 120.0};
  ASSERT_TRUE(r.goal(target).ok());
  for (int i = 0; i < 3000; ++i) {
    if (i % 40 == 0) {
      ASSERT_TRUE(r.goal(target).ok()) << i;
    }
    r.cycle(jitter(rng));
    ASSERT_EQ(r.ctl->faults(), 0U) << "cycle " << i;
  }
  EXPECT_LT((r.ctl->tip_mm() - target).norm(), 0.5);
  EXPECT_EQ(r.ctl->mode(), Mode::kFollowing);
}

TEST(JointController, MarkerLostHoldsThenResumes) {
  Rig r("sim3");
  r.follow();
  ASSERT_TRUE(r.goal({0, 0, 100}).ok());
  r.cycles(500);
  const Eigen::Vector3d held = r.ctl->tip_mm();
  ASSERT_TRUE(r.goal({40, 40, 150}, false).ok());
  r.cycles(300);
  EXPECT_EQ(r.ctl->mode(), Mode::kHolding);
  EXPECT_LT((r.ctl->tip_mm() - held).norm(), 0.2);
  ASSERT_TRUE(r.goal({10, 0, 100}).ok());
  EXPECT_EQ(r.ctl->mode(), Mode::kFollowing);
  r.cycles(1500);
  EXPECT_LT((r.ctl->tip_mm() - Eigen::Vector3d(10, 0, 100)).norm(), 0.5);
}

TEST(JointController, OutOfWorkspaceGoalRefusedRobotHoldsFaultLatched) {
  Rig r("sim3");
  r.follow();
  ASSERT_TRUE(r.goal({0, 0, 100}).ok());
  r.cycles(300);
  const Eigen::Vector3d held = r.ctl->tip_mm();
  EXPECT_EQ(r.goal({0, 0, 900}).reason, Reason::kOutsideWorkspace);
  r.cycle();  // the reaction comes within one cycle
  EXPECT_EQ(r.ctl->mode(), Mode::kHolding);
  EXPECT_NE(r.ctl->faults() & Supervisor::bit(FaultCode::kWorkspace), 0U);
  r.cycles(300);
  EXPECT_LT((r.ctl->tip_mm() - held).norm(), 0.2);
  EXPECT_EQ(r.cmd(CommandCode::kFollow).reason, Reason::kFaultActive);
  ASSERT_TRUE(r.cmd(CommandCode::kFaultReset).ok());
  EXPECT_TRUE(r.cmd(CommandCode::kFollow).ok());
}

TEST(JointController, SilentHostHoldsThenStopsAndDisables) {
  Rig r("sim3");
  r.follow();
  ASSERT_TRUE(r.goal({20, 0, 100}).ok());
  r.cycles(100);
  for (int i = 0; i < 100; ++i) r.cycle(kMs, true);  // silent 100 ms: still following
  EXPECT_EQ(r.ctl->mode(), Mode::kFollowing);
  r.cycle(kMs, true);  // 101 ms
  EXPECT_EQ(r.ctl->mode(), Mode::kHolding);
  EXPECT_NE(r.ctl->faults() & Supervisor::bit(FaultCode::kLinkLost), 0U);
  for (int i = 0; i < 399; ++i) r.cycle(kMs, true);  // 500 ms
  EXPECT_EQ(r.ctl->mode(), Mode::kHolding);
  r.cycle(kMs, true);  // 501 ms: controlled stop, already at rest → fault, drives off
  r.cycle(kMs, true);
  EXPECT_EQ(r.ctl->mode(), Mode::kFault);
  EXPECT_FALSE(r.bus->enabled());
  EXPECT_NE(r.ctl->faults() & Supervisor::bit(FaultCode::kLinkDead), 0U);
  EXPECT_EQ(r.cmd(CommandCode::kHome).reason, Reason::kFaultActive);
  r.cycle();  // host back
  ASSERT_TRUE(r.cmd(CommandCode::kFaultReset).ok());
  EXPECT_EQ(r.ctl->mode(), Mode::kOff);
}

TEST(JointController, DriveFaultDisablesAtOnce) {
  Rig r("sim3");
  r.follow();
  r.bus->plant().set_fault(1, SimFault::kDriveOff);
  r.cycle();
  EXPECT_EQ(r.ctl->mode(), Mode::kFault);
  EXPECT_NE(r.ctl->faults() & Supervisor::bit(FaultCode::kDriveFault), 0U);
  EXPECT_FALSE(r.bus->enabled());
}

TEST(JointController, PhantomTipThroughThePortConverges) {
  Rig r("phantom_premium_1_5");
  r.follow();
  const Eigen::Vector3d start = r.ctl->tip_mm();
  const Eigen::Vector3d target = start + Eigen::Vector3d(10.0, 5.0, -8.0);
  for (int i = 0; i < 4000; ++i) {
    if (i % 500 == 0) {  // the paper's 2 Hz updates
      ASSERT_TRUE(r.goal(target).ok()) << i;
    }
    r.cycle();
  }
  EXPECT_EQ(r.ctl->faults(), 0U);
  EXPECT_LT((r.ctl->tip_mm() - target).norm(), 0.5) << "tip " << r.ctl->tip_mm().transpose();
}

TEST(JointController, HomeAndWorkspaceViewReachTheirPoses) {
  Rig r("arm5");
  ASSERT_TRUE(r.cmd(CommandCode::kStartup).ok());
  r.cycles(30);
  ASSERT_TRUE(r.cmd(CommandCode::kWorkspaceView).ok());
  EXPECT_EQ(r.ctl->mode(), Mode::kMoving);
  for (int i = 0; i < 60000 && r.ctl->mode() == Mode::kMoving; ++i) r.cycle();  // ≤ 60 s
  EXPECT_EQ(r.ctl->mode(), Mode::kIdle);
  for (std::size_t i = 0; i < r.board.n_joints; ++i) {  // within each joint's error bound
    const auto k = static_cast<Eigen::Index>(i);
    EXPECT_LT(std::abs(r.ctl->q_measured()[k] - r.board.view[k]),
              r.board.joints[i].following_error_max)
        << "joint " << i;
  }
  EXPECT_EQ(r.ctl->faults(), 0U);
}

}  // namespace
}  // namespace sonoservo::fw
