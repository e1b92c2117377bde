// The point-robot stand-in controller and the loop statistics, on a simulated clock.
#include <gtest/gtest.h>

#include "app/period_stats.hpp"
#include "app/point_controller.hpp"

namespace sonoservo::fw {
namespace {

using namespace protocol;
constexpr std::int64_t kMs = 1'000'000;

Command cmd(CommandCode c) {
  Command m;
  m.code = c;
  return m;
}

Goal goal(std::uint32_t id, float x, float y, float z, bool valid = true) {
  Goal g;
  g.goal_id = id;
  g.position_mm = {x, y, z};
  g.target_valid = valid;
  return g;
}

TEST(PointController, CommandsIllegalWhenOff) {
  PointController c;
  EXPECT_EQ(c.on_command(cmd(CommandCode::kFollow), 0).reason, Reason::kIllegalInState);
  EXPECT_EQ(c.on_command(cmd(CommandCode::kHome), 0).reason, Reason::kIllegalInState);
  EXPECT_TRUE(c.on_command(cmd(CommandCode::kStartup), 0).ok());
  EXPECT_EQ(c.on_command(cmd(CommandCode::kStartup), 0).reason, Reason::kIllegalInState);
  EXPECT_EQ(c.mode(), Mode::kIdle);
}

TEST(PointController, FollowsGoalsAndConverges) {
  PointController c;
  std::int64_t t = 0;
  c.on_command(cmd(CommandCode::kStartup), t);
  c.on_command(cmd(CommandCode::kFollow), t);
  ASSERT_EQ(c.on_goal(goal(1, 30.F, -20.F, 120.F), t), Reason::kNone);
  for (int i = 0; i < 3000; ++i) {
    t += kMs;
    if (i % 40 == 0) c.on_goal(goal(static_cast<std::uint32_t>(2 + i), 30.F, -20.F, 120.F), t);
    c.step(t, 1e-3, t);
  }
  EXPECT_NEAR(c.tip_mm()[0], 30.0, 0.01);
  EXPECT_NEAR(c.tip_mm()[1], -20.0, 0.01);
  EXPECT_NEAR(c.tip_mm()[2], 120.0, 0.01);
  EXPECT_EQ(c.mode(), Mode::kFollowing);
}

TEST(PointController, StaleAndOutOfWorkspaceGoalsRefusedRobotHolds) {
  PointController c;
  c.on_command(cmd(CommandCode::kStartup), 0);
  c.on_command(cmd(CommandCode::kFollow), 0);
  ASSERT_EQ(c.on_goal(goal(5, 0.F, 0.F, 100.F), 0), Reason::kNone);
  EXPECT_EQ(c.on_goal(goal(5, 10.F, 0.F, 100.F), 0), Reason::kStaleGoal);
  EXPECT_EQ(c.on_goal(goal(4, 10.F, 0.F, 100.F), 0), Reason::kStaleGoal);
  const auto before = c.tip_mm();
  EXPECT_EQ(c.on_goal(goal(6, 0.F, 0.F, 900.F), 0), Reason::kOutsideWorkspace);
  for (int i = 1; i <= 100; ++i) c.step(i * kMs, 1e-3, i * kMs);
  EXPECT_EQ(c.mode(), Mode::kHolding);
  EXPECT_NEAR(c.tip_mm()[2], before[2], 1e-9);
  EXPECT_NE(c.faults() & (1U << static_cast<unsigned>(FaultCode::kWorkspace)), 0U);
}

TEST(PointController, MarkerLostHolds) {
  PointController c;
  c.on_command(cmd(CommandCode::kStartup), 0);
  c.on_command(cmd(CommandCode::kFollow), 0);
  ASSERT_EQ(c.on_goal(goal(1, 0.F, 0.F, 100.F), 0), Reason::kNone);
  ASSERT_EQ(c.on_goal(goal(2, 50.F, 50.F, 200.F, false), kMs), Reason::kNone);
  for (int i = 2; i < 200; ++i) c.step(i * kMs, 1e-3, i * kMs);
  EXPECT_EQ(c.mode(), Mode::kHolding);
  EXPECT_NEAR(c.tip_mm()[0], 0.0, 1e-9);
  EXPECT_EQ(c.on_goal(goal(3, 10.F, 0.F, 100.F), 200 * kMs), Reason::kNone);
  EXPECT_EQ(c.mode(), Mode::kFollowing);
}

TEST(PointController, LinkWatchdogHoldsThenStops) {
  PointControllerConfig cfg;
  PointController c(cfg);
  c.on_command(cmd(CommandCode::kStartup), 0);
  c.on_command(cmd(CommandCode::kFollow), 0);
  c.on_goal(goal(1, 10.F, 0.F, 100.F), 0);
  const std::int64_t last_rx = 0;
  std::int64_t t = 0;
  // Within the hold timeout nothing happens.
  for (; t <= cfg.hold_timeout_ns; t += kMs) c.step(t, 1e-3, last_rx);
  EXPECT_EQ(c.mode(), Mode::kFollowing);
  // One cycle past it: hold.
  t += kMs;
  c.step(t, 1e-3, last_rx);
  EXPECT_EQ(c.mode(), Mode::kHolding);
  EXPECT_NE(c.faults() & (1U << static_cast<unsigned>(FaultCode::kLinkLost)), 0U);
  for (; t <= cfg.stop_timeout_ns; t += kMs) c.step(t, 1e-3, last_rx);
  c.step(t + kMs, 1e-3, last_rx);
  EXPECT_EQ(c.mode(), Mode::kOff);
  EXPECT_NE(c.faults() & (1U << static_cast<unsigned>(FaultCode::kLinkDead)), 0U);
}

TEST(PeriodStats, PercentilesOfKnownDistribution) {
  PeriodStats s;
  for (int i = 0; i < 990; ++i) s.add(1'000'000, false);
  for (int i = 0; i < 10; ++i) s.add(3'000'000, true);
  s.roll_window();
  const auto l = s.snapshot();
  // Percentiles are reported as the upper edge of their 1 µs bin.
  EXPECT_EQ(l.period_p50_ns, 1'001'000U);
  EXPECT_EQ(l.period_p99_ns, 1'001'000U);
  EXPECT_EQ(l.period_max_ns, 3'000'000U);
  EXPECT_EQ(l.overruns, 10U);
  EXPECT_EQ(l.cycles, 1000U);
  s.add(2'000'000, false);
  s.roll_window();
  EXPECT_EQ(s.snapshot().period_p50_ns, 2'000'000U);  // capped at the window's maximum
  EXPECT_EQ(s.snapshot().cycles, 1001U);
}

}  // namespace
}  // namespace sonoservo::fw
