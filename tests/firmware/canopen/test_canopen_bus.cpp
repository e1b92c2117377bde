// CanopenBus against scripted drives: the start-up sequence on the wire, the CiA 402 power
// sequence, setpoints and feedback in joint units, counters.
#include "canopen/canopen_bus.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "canopen/cia301.hpp"
#include "canopen/pdo_config.hpp"
#include "scripted_drive.hpp"
#include "sonoservo/protocol/types.hpp"

namespace sonoservo::canopen {
namespace {

using test::World;
constexpr double kTwoPi = 6.283185307179586;
constexpr double kCountsPerRad = 4096.0 * 10.0 / kTwoPi;  // make_board: 4096 counts, gear 10

fw::Board three(fw::DriveMode m0 = fw::DriveMode::kPosition,
                fw::DriveMode m1 = fw::DriveMode::kVelocity,
                fw::DriveMode m2 = fw::DriveMode::kTorque) {
  return test::make_board({m0, m1, m2});
}

TEST(CanopenBus, InitConfiguresEveryDriveAndStartsThem) {
  World w(three());
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  // 3 joints every 1 ms at 1 Mbit/s do not fit (docs/buses.md): init() says so.
  EXPECT_EQ(w.bus.warnings(),
            "canopen: cyclic bus load 117 % at worst-case stuffing (1169 of 1000 bit times per "
            "SYNC): use a SYNC divider, a slower TPDO2 or a faster bus\n");
  for (std::size_t i = 0; i < 3; ++i) {
    const test::ScriptedDrive& d = *w.drives[i];
    EXPECT_EQ(d.nmt, 0x05) << i;
    // Every write of the plan arrived, in order, with its value and size.
    const DriveConfigPlan plan = build_drive_config(w.board, i);
    ASSERT_EQ(d.writes.size(), plan.count) << i;
    for (std::size_t k = 0; k < plan.count; ++k) {
      EXPECT_EQ(d.writes[k].index, plan.writes[k].index) << i << ":" << k;
      EXPECT_EQ(d.writes[k].sub, plan.writes[k].sub) << i << ":" << k;
      EXPECT_EQ(d.writes[k].value, plan.writes[k].value) << i << ":" << k;
      EXPECT_EQ(d.writes[k].size, plan.writes[k].size) << i << ":" << k;
    }
    EXPECT_TRUE(w.bus.master().drive(i).has_tpdo1);
    EXPECT_TRUE(w.bus.master().drive(i).has_tpdo2);
  }
  // First frames: NMT reset communication per node; NMT start per node after configuration.
  const auto& log = w.transport.sent_log;
  ASSERT_GE(log.size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(log[i].id, 0x000U);
    EXPECT_EQ(log[i].data[0], 0x82);
    EXPECT_EQ(log[i].data[1], i + 1);
  }
  int starts = 0;
  for (const auto& f : log) starts += (f.id == 0 && f.data[0] == 0x01) ? 1 : 0;
  EXPECT_EQ(starts, 3);
  EXPECT_EQ(w.bus.fault_bits(), 0U);
  EXPECT_EQ(w.bus.fault_joint(), 0xFF);
}

TEST(CanopenBus, EnableRunsThePowerSequenceHoldingPosition) {
  World w(three(fw::DriveMode::kPosition, fw::DriveMode::kPosition, fw::DriveMode::kPosition));
  w.drives[0]->set(0x6064, 0, 12345, 4);  // the axis is not at zero
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  for (int k = 0; k < 5; ++k) w.cycle();
  EXPECT_FALSE(w.bus.enabled());
  const int cycles = w.enable();
  ASSERT_GT(cycles, 0);
  EXPECT_LE(cycles, 6);
  EXPECT_TRUE(w.bus.enabled());
  // The drive saw 0x00 … then shutdown, switch on, enable operation.
  std::vector<std::uint16_t> seen;
  for (const std::uint16_t cw : w.drives[0]->controlwords) {
    if (seen.empty() || seen.back() != cw) seen.push_back(cw);
  }
  EXPECT_EQ(seen, (std::vector<std::uint16_t>{0x00, 0x06, 0x07, 0x0F}));
  // Target held at the actual position throughout: nothing jumps.
  EXPECT_EQ(static_cast<std::int32_t>(w.drives[0]->get(0x607A, 0)), 12345);
  EXPECT_EQ(static_cast<std::int32_t>(w.drives[0]->get(0x6064, 0)), 12345);
  EXPECT_NEAR(w.feedback[0].position, 12345 / kCountsPerRad, 1e-12);
  EXPECT_EQ(w.bus.fault_bits(), 0U);

  // Disable: controlword 0x00 at once, back to switch-on disabled.
  w.bus.disable();
  EXPECT_FALSE(w.bus.enabled());
  w.cycle();
  w.cycle();
  EXPECT_EQ(w.drives[0]->controlwords.back(), 0x00);
  EXPECT_EQ(w.drives[0]->statusword & 0x4F, 0x40);
}

TEST(CanopenBus, PositionCommandsAndFeedbackInJointUnits) {
  World w(three(fw::DriveMode::kPosition, fw::DriveMode::kPosition, fw::DriveMode::kPosition));
  w.board.joints[2].type = fw::JointType::kPrismatic;
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  ASSERT_GT(w.enable(), 0);
  std::array<fw::JointCommand, 3> cmd{};
  cmd[0].position = 1.0;    // rad
  cmd[1].position = -0.25;  // rad
  cmd[2].position = 3.0;    // mm (gear 10 rad/mm)
  w.cycle(cmd);
  EXPECT_EQ(static_cast<std::int32_t>(w.drives[0]->get(0x607A, 0)), std::lround(kCountsPerRad));
  EXPECT_EQ(static_cast<std::int32_t>(w.drives[1]->get(0x607A, 0)),
            std::lround(-0.25 * kCountsPerRad));
  EXPECT_EQ(static_cast<std::int32_t>(w.drives[2]->get(0x607A, 0)),
            std::lround(3.0 * kCountsPerRad));
  w.cycle(cmd);  // feedback of the SYNC that applied them
  EXPECT_NEAR(w.feedback[0].position, 1.0, 1.0 / kCountsPerRad);
  EXPECT_NEAR(w.feedback[1].position, -0.25, 1.0 / kCountsPerRad);
  EXPECT_NEAR(w.feedback[2].position, 3.0, 1.0 / kCountsPerRad);
  EXPECT_TRUE(w.feedback[0].alive);
  EXPECT_FALSE(w.feedback[0].fault);
}

TEST(CanopenBus, VelocityAndTorqueUnits) {
  fw::Board b = three(fw::DriveMode::kVelocity, fw::DriveMode::kTorque, fw::DriveMode::kTorque);
  b.joints[2].type = fw::JointType::kPrismatic;
  World w(b);
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  ASSERT_GT(w.enable(), 0);
  std::array<fw::JointCommand, 3> cmd{};
  // Velocity: q̇_ref + kp·(q_ref − q) with kp = 20 /s, q = 0: 0.5 + 20·0.01 = 0.7 rad/s.
  cmd[0].position = 0.01;
  cmd[0].velocity = 0.5;
  // Torque: rated 1.5 N·m at the motor, gear 10 → 1 ‰ = 0.015 N·m at the joint; 1.5 N·m = 100 ‰.
  cmd[1].effort = 1.5;
  // Prismatic, gear 10 rad/mm → 1 ‰ = 0.0015 N·m · 10 · 1000 = 15 N; 300 N = 20 ‰.
  cmd[2].effort = 300.0;
  w.cycle(cmd);
  EXPECT_EQ(static_cast<std::int32_t>(w.drives[0]->get(0x60FF, 0)),
            std::lround(0.7 * kCountsPerRad));
  EXPECT_EQ(static_cast<std::int16_t>(w.drives[1]->get(0x6071, 0)), 100);
  EXPECT_EQ(static_cast<std::int16_t>(w.drives[2]->get(0x6071, 0)), 20);
  w.cycle(cmd);
  EXPECT_NEAR(w.feedback[0].velocity, 0.7, 1.0 / kCountsPerRad);
  EXPECT_NEAR(w.feedback[1].effort, 1.5, 1e-9);
  EXPECT_NEAR(w.feedback[2].effort, 300.0, 1e-9);
  // Saturation: far beyond int16 per-mille.
  cmd[1].effort = 1e9;
  w.cycle(cmd);
  EXPECT_EQ(static_cast<std::int16_t>(w.drives[1]->get(0x6071, 0)), 32767);
}

TEST(CanopenBus, WritesAreIgnoredWhileNotEnabled) {
  World w(three(fw::DriveMode::kPosition, fw::DriveMode::kPosition, fw::DriveMode::kPosition));
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  std::array<fw::JointCommand, 3> cmd{};
  cmd[0].position = 2.0;
  w.cycle(cmd);
  w.cycle(cmd);
  EXPECT_EQ(w.drives[0]->get(0x607A, 0), 0U);
}

TEST(CanopenBus, QuickStop) {
  World w(three());
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  ASSERT_GT(w.enable(), 0);
  w.bus.quick_stop();
  w.cycle();
  EXPECT_EQ(w.drives[0]->controlwords.back(), 0x02);
  w.cycle();
  w.cycle();
  EXPECT_FALSE(w.bus.enabled());
  EXPECT_EQ(w.drives[0]->statusword & 0x4F, 0x40);  // the scripted ramp ends at once
}

TEST(CanopenBus, EachCycleSendsTheRpdosThenOneSync) {
  World w(three());
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  w.transport.sent_log.clear();
  w.cycle();
  const auto& log = w.transport.sent_log;
  ASSERT_EQ(log.size(), 4U);
  EXPECT_EQ(log[0].id, 0x201U);
  EXPECT_EQ(log[0].len, 7);
  EXPECT_EQ(log[1].id, 0x202U);
  EXPECT_EQ(log[1].len, 7);
  EXPECT_EQ(log[2].id, 0x203U);
  EXPECT_EQ(log[2].len, 5);
  EXPECT_EQ(log[3].id, 0x080U);
  EXPECT_EQ(log[3].len, 0);
  EXPECT_EQ(log[0].data[6], 8);   // modes of operation in the RPDO: CSP
  EXPECT_EQ(log[1].data[6], 9);   // CSV
  EXPECT_EQ(log[2].data[4], 10);  // CST
}

TEST(CanopenBus, MalformedAndUnknownFramesAreCountedAndDropped) {
  World w(three());
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  w.cycle();
  const MasterCounters before = w.bus.master().counters();
  const double q0 = w.feedback[0].position;
  can::CanFrame f;
  f.id = 0x181;  // TPDO1 of node 1, one byte short
  f.len = 6;
  f.data = {0x08, 0x00, 0xFF, 0xFF, 0xFF, 0x7F, 0, 0};
  w.transport.to_master.push(f);
  f.id = 0x281;  // TPDO2, too long
  f.len = 8;
  w.transport.to_master.push(f);
  f.id = 0x701;  // heartbeat of two bytes
  f.len = 2;
  w.transport.to_master.push(f);
  f.id = 0x081;  // EMCY of 3 bytes
  f.len = 3;
  w.transport.to_master.push(f);
  f.id = 0x18A;  // node 10: not ours
  f.len = 7;
  w.transport.to_master.push(f);
  f.id = 0x123;
  f.extended = true;
  w.transport.to_master.push(f);
  f = can::CanFrame{};
  f.id = 0x381;  // TPDO3 of our node: not configured, ignored
  f.len = 8;
  w.transport.to_master.push(f);
  w.cycle();
  const MasterCounters& c = w.bus.master().counters();
  EXPECT_EQ(c.malformed - before.malformed, 4U);
  EXPECT_EQ(c.unknown_ignored - before.unknown_ignored, 3U);
  EXPECT_EQ(w.feedback[0].position, q0);  // nothing taken from the short TPDO
  EXPECT_FALSE(w.feedback[0].fault);
  EXPECT_EQ(w.bus.fault_bits(), 0U);
  EXPECT_GT(c.frames_handled, before.frames_handled);
}

TEST(CanopenBus, BusOffRaisesBusErrorAndRestartsPeriodically) {
  World w(three());
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  w.cycle();
  w.transport.bus_state = can::BusState::kBusOff;
  w.cycle();
  constexpr auto kBus = 1U << static_cast<unsigned>(protocol::FaultCode::kBusError);
  EXPECT_NE(w.bus.fault_bits() & kBus, 0U);
  EXPECT_EQ(w.bus.fault_message(), "mem:test: CAN controller is bus-off, restarting");
  EXPECT_EQ(w.transport.restarts, 1);
  for (int k = 0; k < 99; ++k) w.cycle();
  EXPECT_EQ(w.transport.restarts, 1);  // one attempt per 100 ms
  w.transport.restart_succeeds = true;
  w.cycle();
  EXPECT_EQ(w.transport.restarts, 2);
  w.cycle();
  w.cycle();
  EXPECT_EQ(w.bus.fault_bits() & kBus, 0U);
  EXPECT_GT(w.bus.counters().tx_dropped, 0U);
}

/// Worst-case wire bits of one cycle: the master's RPDOs and SYNC, the drives' TPDOs.
unsigned cycle_bits(World& w, unsigned& frames) {
  w.transport.sent_log.clear();
  w.cycle();
  unsigned bits = 0;
  frames = 0;
  for (const auto& f : w.transport.sent_log) {
    bits += can::wire_bits_worst(f);
    ++frames;
  }
  for (std::size_t i = 0; i < w.transport.to_master.size(); ++i) {
    const can::CanFrame& f = w.transport.to_master.at(i);
    if (f.id >= 0x700) continue;  // heartbeats: counted separately (every 5 ms here)
    bits += can::wire_bits_worst(f);
    ++frames;
  }
  return bits;
}

TEST(CanopenBus, BusLoadPerCycle) {
  // 1 Mbit/s and 1 ms: 1000 bit times per cycle.
  for (const std::size_t n : {3U, 6U}) {
    World w(test::make_board(std::vector<fw::DriveMode>(n, fw::DriveMode::kPosition)));
    std::string err;
    ASSERT_TRUE(w.init(err)) << err;
    w.cycle();
    unsigned frames = 0;
    const unsigned bits = cycle_bits(w, frames);
    // Per joint: RPDO1 7 B (125 bits) + TPDO1 7 B (125) + TPDO2 6 B (115); SYNC 55.
    EXPECT_EQ(frames, 3 * n + 1);
    EXPECT_EQ(bits, 365 * n + 55);
    RecordProperty("bits_" + std::to_string(n), static_cast<int>(bits));
    // The estimate adds the heartbeats (65 bits every 5 ms per drive here).
    const BusLoad load = estimate_bus_load(w.board);
    EXPECT_EQ(load.frames_per_sync, 3 * n + 1);
    EXPECT_DOUBLE_EQ(load.bits_per_sync, bits + 13.0 * static_cast<double>(n));
    EXPECT_DOUBLE_EQ(load.capacity_bits, 1000.0);
  }
  EXPECT_EQ(can::wire_bits_worst(sync_frame()), 55U);
  can::CanFrame hb;
  hb.id = 0x701;
  hb.len = 1;
  EXPECT_EQ(can::wire_bits_worst(hb), 65U);
}

TEST(CanopenBus, SyncDividerAndSlowTpdo2) {
  CanopenOptions opt;
  opt.sync_divider = 2;
  opt.tpdo2_every = 4;
  World w(three(fw::DriveMode::kPosition, fw::DriveMode::kPosition, fw::DriveMode::kPosition), opt);
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  EXPECT_EQ(w.drives[0]->get(0x1801, 2), 4U);
  EXPECT_EQ(w.drives[0]->get(0x1006, 0), 2000U);
  EXPECT_EQ(w.drives[0]->get(0x60C2, 1), 2U);
  EXPECT_EQ(static_cast<std::int8_t>(w.drives[0]->get(0x60C2, 2)), -3);
  ASSERT_GT(w.enable(), 0);
  EXPECT_EQ(w.bus.warnings(), "");  // 3 · 250 + 55 + 3 · 115 / 4 + 3 · 26 of 2000 bits: 48 %
  EXPECT_NEAR(estimate_bus_load(w.board, opt).fraction(), 0.4846, 1e-4);
  int syncs = 0;
  for (int k = 0; k < 100; ++k) {
    w.transport.sent_log.clear();
    w.cycle();
    for (const auto& f : w.transport.sent_log) syncs += f.id == 0x080 ? 1 : 0;
    ASSERT_EQ(w.bus.fault_bits(), 0U) << k << ": " << w.bus.fault_message();
  }
  EXPECT_EQ(syncs, 50);
  EXPECT_TRUE(w.feedback[0].alive);
}

}  // namespace
}  // namespace sonoservo::canopen
