// Homing through the drives (JointBus::start_homing, CiA 402 homing mode): the controller waits
// without commanding motion while the drives home, then moves to the board's home pose; a
// failed homing leaves it idle and not homed. The drives are the simulated joints behind a
// scripted decorator that plays the homing states.
#include <gtest/gtest.h>

#include "joint_controller_rig.hpp"

namespace sonoservo::fw {
namespace {

using protocol::CommandCode;
using protocol::Mode;
using test::Rig;

/// Forwards to the simulated joints; homing is scripted by the test.
class HomingBus final : public JointBus {
 public:
  explicit HomingBus(SimBus& inner) : inner_(inner) {}
  bool init(std::string& error) override { return inner_.init(error); }
  void enable() override { inner_.enable(); }
  void disable() override { inner_.disable(); }
  [[nodiscard]] bool enabled() const override { return inner_.enabled(); }
  void read(std::span<JointFeedback> out) override { inner_.read(out); }
  void write(std::span<const JointCommand> cmds) override {
    ++writes;
    last = cmds[0];
    inner_.write(cmds);
  }
  [[nodiscard]] std::uint32_t fault_bits() const override { return inner_.fault_bits(); }
  [[nodiscard]] std::uint8_t fault_joint() const override { return inner_.fault_joint(); }
  bool start_homing() override {
    ++starts;
    state = 1;
    return true;
  }
  [[nodiscard]] int homing_state() const override { return state; }

  int state = 0;
  int starts = 0;
  int writes = 0;
  JointCommand last;

 private:
  SimBus& inner_;
};

struct HomingRig {
  Rig r{"sim3"};
  HomingBus bus{*r.bus};
  HomingRig() {
    r.ctl = std::make_unique<JointController>(r.board, *r.scripted, bus);
    EXPECT_TRUE(r.cmd(CommandCode::kStartup).ok());
    r.cycles(30);
    EXPECT_EQ(r.ctl->mode(), Mode::kIdle);
    // Start somewhere other than home, so the move after homing is visible.
    EXPECT_TRUE(r.cmd(CommandCode::kMoveJoint, {30.F, -20.F, 140.F}).ok());
    for (int i = 0; i < 10000 && r.ctl->mode() == Mode::kMoving; ++i) r.cycle();
    EXPECT_EQ(r.ctl->mode(), Mode::kIdle);
  }
  bool homed() { return (r.ctl->state(r.t).flags & protocol::state_flags::kHomed) != 0; }
};

TEST(JointControllerHoming, DrivesHomeFirstThenTheRobotMovesHome) {
  HomingRig h;
  const JointVector before = h.r.ctl->q_measured();
  ASSERT_TRUE(h.r.cmd(CommandCode::kHome).ok());
  EXPECT_EQ(h.bus.starts, 1);
  EXPECT_EQ(h.r.ctl->mode(), Mode::kHoming);
  EXPECT_FALSE(h.homed());
  // While the drives home, the controller commands no motion: the joints stay where they were.
  h.r.cycles(500);
  EXPECT_EQ(h.r.ctl->mode(), Mode::kHoming);
  EXPECT_LT((h.r.ctl->q_measured() - before).norm(), 0.01);
  EXPECT_NEAR(h.bus.last.position, before[0], 0.01);
  EXPECT_FALSE(h.homed());
  h.bus.state = 2;  // homing attained
  h.r.cycle();
  EXPECT_EQ(h.r.ctl->mode(), Mode::kHoming);  // now the move to the home pose
  for (int i = 0; i < 10000 && h.r.ctl->mode() == Mode::kHoming; ++i) h.r.cycle();
  EXPECT_EQ(h.r.ctl->mode(), Mode::kIdle);
  EXPECT_TRUE(h.homed());
  h.r.cycles(200);  // the drives' own loops settle
  EXPECT_GT((before - h.r.board.home).norm(), 40.0);
  EXPECT_LT((h.r.ctl->q_measured() - h.r.board.home).norm(), 0.1);
  EXPECT_EQ(h.r.ctl->faults(), 0U);
}

TEST(JointControllerHoming, FailedHomingLeavesTheRobotIdleAndNotHomed) {
  HomingRig h;
  const JointVector before = h.r.ctl->q_measured();
  ASSERT_TRUE(h.r.cmd(CommandCode::kHome).ok());
  h.r.cycles(100);
  h.bus.state = -1;
  h.r.cycle();
  EXPECT_EQ(h.r.ctl->mode(), Mode::kIdle);
  EXPECT_FALSE(h.homed());
  h.r.cycles(200);
  EXPECT_LT((h.r.ctl->q_measured() - before).norm(), 0.01);  // nothing moved
}

TEST(JointControllerHoming, StopDuringHomingEndsIt) {
  HomingRig h;
  ASSERT_TRUE(h.r.cmd(CommandCode::kHome).ok());
  h.r.cycles(50);
  ASSERT_TRUE(h.r.cmd(CommandCode::kStop).ok());
  for (int i = 0; i < 2000 && h.r.ctl->mode() == Mode::kStopping; ++i) h.r.cycle();
  EXPECT_NE(h.r.ctl->mode(), Mode::kHoming);
  h.bus.state = 2;  // a late "attained" must not start the move home
  const JointVector q = h.r.ctl->q_measured();
  h.r.cycles(300);
  EXPECT_LT((h.r.ctl->q_measured() - q).norm(), 0.01);
  EXPECT_FALSE(h.homed());
}

}  // namespace
}  // namespace sonoservo::fw
