// The simulated CiA 402 drive: the power state machine from every state under every command,
// NMT slave behaviour, heartbeat timing on a simulated clock, EMCY, generic PDO mapping, the
// modes csp/csv/cst and homing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "drive_rig.hpp"
#include "sim_drives/fault_command.hpp"

namespace sonoservo::host::sim_drives::test {
namespace {

using C = Cia402Command;
using S = Cia402State;
using canopen::NmtCommand;

TEST(Cia402State, ControlwordDecoding) {
  EXPECT_EQ(decode_controlword(0x0006), C::kShutdown);
  EXPECT_EQ(decode_controlword(0x0007), C::kSwitchOn);
  EXPECT_EQ(decode_controlword(0x000F), C::kEnableOperation);
  EXPECT_EQ(decode_controlword(0x001F), C::kEnableOperation);  // + homing start
  EXPECT_EQ(decode_controlword(0x0000), C::kDisableVoltage);
  EXPECT_EQ(decode_controlword(0x000D), C::kDisableVoltage);
  EXPECT_EQ(decode_controlword(0x0002), C::kQuickStop);
  EXPECT_EQ(decode_controlword(0x000B), C::kQuickStop);
  EXPECT_EQ(decode_controlword(0x0080), C::kFaultReset);
}

TEST(Cia402State, EveryStateUnderEveryCommand) {
  // Expected next state, rows: states in enum order; columns: the commands in `cmds`.
  const std::array<C, 7> cmds{C::kNone,           C::kShutdown,  C::kSwitchOn,  C::kEnableOperation,
                              C::kDisableVoltage, C::kQuickStop, C::kFaultReset};
  const std::array<std::array<S, 7>, 8> expect{{
      // not ready → switch on disabled whatever the command (self-test done)
      {S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kSwitchOnDisabled,
       S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kSwitchOnDisabled},
      {S::kSwitchOnDisabled, S::kReadyToSwitchOn, S::kSwitchOnDisabled, S::kSwitchOnDisabled,
       S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kSwitchOnDisabled},
      {S::kReadyToSwitchOn, S::kReadyToSwitchOn, S::kSwitchedOn, S::kOperationEnabled,
       S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kReadyToSwitchOn},
      {S::kSwitchedOn, S::kReadyToSwitchOn, S::kSwitchedOn, S::kOperationEnabled,
       S::kSwitchOnDisabled, S::kSwitchOnDisabled, S::kSwitchedOn},
      {S::kOperationEnabled, S::kReadyToSwitchOn, S::kSwitchedOn, S::kOperationEnabled,
       S::kSwitchOnDisabled, S::kQuickStopActive, S::kOperationEnabled},
      {S::kQuickStopActive, S::kQuickStopActive, S::kQuickStopActive, S::kOperationEnabled,
       S::kSwitchOnDisabled, S::kQuickStopActive, S::kQuickStopActive},
      {S::kFaultReactionActive, S::kFaultReactionActive, S::kFaultReactionActive,
       S::kFaultReactionActive, S::kFaultReactionActive, S::kFaultReactionActive,
       S::kFaultReactionActive},
      {S::kFault, S::kFault, S::kFault, S::kFault, S::kFault, S::kFault, S::kSwitchOnDisabled},
  }};
  for (std::size_t s = 0; s < expect.size(); ++s) {
    for (std::size_t c = 0; c < cmds.size(); ++c) {
      EXPECT_EQ(next_state(static_cast<S>(s), cmds[c], true), expect[s][c])
          << "state " << state_name(static_cast<S>(s)) << ", command " << c;
    }
  }
  EXPECT_EQ(next_state(S::kFault, C::kFaultReset, false), S::kFault);
  for (std::size_t s = 0; s < expect.size(); ++s) {
    EXPECT_EQ(state_of_statusword(state_bits(static_cast<S>(s))), static_cast<S>(s));
  }
}

/// Puts node 1 of the rig through shutdown → switch on → enable over SDO in `mode`.
void enable(Rig& rig, std::int8_t mode, std::uint8_t node = 1) {
  ASSERT_EQ(rig.write(node, 0x6060, 0, static_cast<std::uint8_t>(mode), 1), 0U);
  for (const std::uint16_t cw : {0x06, 0x07, 0x0F}) {
    ASSERT_EQ(rig.write(node, 0x6040, 0, cw, 2), 0U);
  }
  ASSERT_EQ(rig.net->by_node(node)->state(), S::kOperationEnabled);
}

std::uint16_t statusword(Rig& rig, std::uint8_t node) {
  std::uint32_t v = 0;
  EXPECT_EQ(rig.read(node, 0x6041, 0, v), 0U);
  return static_cast<std::uint16_t>(v);
}

TEST(Cia402Drive, StatuswordFollowsTheControlword) {
  Rig rig;
  rig.run_ms(2);
  EXPECT_EQ(statusword(rig, 1) & 0x4F, 0x40);  // switch on disabled
  ASSERT_EQ(rig.write(1, 0x6040, 0, 0x06, 2), 0U);
  rig.run_ms(1);
  EXPECT_EQ(statusword(rig, 1) & 0x6F, 0x21);
  ASSERT_EQ(rig.write(1, 0x6040, 0, 0x07, 2), 0U);
  rig.run_ms(1);
  EXPECT_EQ(statusword(rig, 1) & 0x6F, 0x23);
  ASSERT_EQ(rig.write(1, 0x6040, 0, 0x0F, 2), 0U);
  rig.run_ms(1);
  EXPECT_EQ(statusword(rig, 1) & 0x6F, 0x27);
  ASSERT_EQ(rig.write(1, 0x6040, 0, 0x02, 2), 0U);  // quick stop
  rig.run_ms(1);
  EXPECT_EQ(statusword(rig, 1) & 0x6F, 0x07);
  ASSERT_EQ(rig.write(1, 0x6040, 0, 0x00, 2), 0U);
  rig.run_ms(1);
  EXPECT_EQ(statusword(rig, 1) & 0x4F, 0x40);
  EXPECT_NE(statusword(rig, 1) & sw::kRemote, 0);
}

TEST(Cia402Drive, BootUpAndNmtStates) {
  Rig rig;
  // Reset communication for everyone: three boot-ups with data 0.
  auto out = rig.nmt(NmtCommand::kResetCommunication, 0);
  for (std::uint8_t n = 1; n <= 3; ++n) {
    const can::CanFrame* b = find_id(out, canopen::kHeartbeatBase + n);
    ASSERT_NE(b, nullptr) << "node " << int(n);
    EXPECT_EQ(b->len, 1);
    EXPECT_EQ(b->data[0], 0x00);
  }
  // Addressed to node 2 only.
  out = rig.nmt(NmtCommand::kResetNode, 2);
  EXPECT_EQ(out.size(), 1U);
  EXPECT_EQ(count_id(out, 0x702), 1);
  // Pre-operational: SYNC gives no PDOs.
  EXPECT_TRUE(rig.sync().empty());
  rig.nmt(NmtCommand::kStart, 0);
  out = rig.sync();
  for (std::uint8_t n = 1; n <= 3; ++n) {
    EXPECT_EQ(count_id(out, canopen::kTpdo1Base + n), 1);
    EXPECT_EQ(count_id(out, canopen::kTpdo2Base + n), 1);
  }
  const can::CanFrame* t1 = find_id(out, 0x181);
  ASSERT_NE(t1, nullptr);
  EXPECT_EQ(t1->len, 7);  // statusword, position, mode display
  // Stopped: no SDO answers, no PDOs, heartbeat 0x04 still produced.
  ASSERT_EQ(rig.write(1, 0x1017, 0, 5, 2), 0U);
  rig.nmt(NmtCommand::kStop, 1);
  std::uint32_t v = 0;
  EXPECT_EQ(rig.read(1, 0x1000, 0, v), 0xFFFF'FFFFU);
  EXPECT_EQ(count_id(rig.sync(), 0x181), 0);
  out = rig.run_ms(10);
  const can::CanFrame* hb = find_id(out, 0x701);
  ASSERT_NE(hb, nullptr);
  EXPECT_EQ(hb->data[0], 0x04);
  rig.nmt(NmtCommand::kPreOperational, 1);
  EXPECT_EQ(rig.read(1, 0x1000, 0, v), 0U);
}

TEST(Cia402Drive, ResetCommunicationKeepsApplicationObjects) {
  Rig rig;
  ASSERT_EQ(rig.write(1, 0x1017, 0, 20, 2), 0U);
  ASSERT_EQ(rig.write(1, 0x607A, 0, 1234, 4), 0U);
  rig.nmt(NmtCommand::kResetCommunication, 1);
  std::uint32_t v = 0;
  ASSERT_EQ(rig.read(1, 0x1017, 0, v), 0U);
  EXPECT_EQ(v, 0U);
  ASSERT_EQ(rig.read(1, 0x607A, 0, v), 0U);
  EXPECT_EQ(v, 1234U);
  rig.nmt(NmtCommand::kResetNode, 1);
  ASSERT_EQ(rig.read(1, 0x607A, 0, v), 0U);
  EXPECT_EQ(v, 0U);
}

TEST(Cia402Drive, HeartbeatTimingOnASimulatedClock) {
  Rig rig;
  rig.run_ms(50);
  ASSERT_EQ(rig.write(2, 0x1017, 0, 10, 2), 0U);
  const std::int64_t t_write = rig.now;
  std::vector<std::int64_t> times;
  // A heartbeat due at t leaves in the plant step that starts at t (collected by t + 1 ms).
  for (int ms = 0; ms < 105; ++ms) {
    for (const auto& f : rig.run_ms(1)) {
      if (f.id == 0x702) {
        times.push_back(rig.now);
        EXPECT_EQ(f.data[0], 0x7F);  // pre-operational
      }
    }
  }
  ASSERT_EQ(times.size(), 10U);
  EXPECT_LE(times[0] - t_write, 11'000'000);
  for (std::size_t i = 1; i < times.size(); ++i) EXPECT_EQ(times[i] - times[i - 1], 10'000'000);
  rig.net->by_node(2)->set_heartbeat_stopped(true);
  EXPECT_EQ(count_id(rig.run_ms(50), 0x702), 0);
  rig.net->by_node(2)->set_heartbeat_stopped(false);
  EXPECT_EQ(count_id(rig.run_ms(50), 0x702), 5);
}

TEST(Cia402Drive, FaultSendsEmcyAndFaultResetClearsIt) {
  Rig rig;
  enable(rig, op_mode::kCsp);
  rig.nmt(NmtCommand::kStart, 0);
  rig.net->by_node(1)->trip(0x2310, rig.net->plant(), rig.net->output());
  auto out = rig.take();
  const can::CanFrame* e = find_id(out, 0x081);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->len, 8);
  EXPECT_EQ(e->data[0], 0x10);
  EXPECT_EQ(e->data[1], 0x23);
  EXPECT_EQ(e->data[2], 0x03);  // generic + current
  rig.run_ms(2);
  EXPECT_EQ(rig.net->by_node(1)->state(), S::kFault);
  EXPECT_EQ(statusword(rig, 1) & 0x4F, 0x08);
  std::uint32_t v = 0;
  ASSERT_EQ(rig.read(1, 0x603F, 0, v), 0U);
  EXPECT_EQ(v, 0x2310U);
  ASSERT_EQ(rig.read(1, 0x1001, 0, v), 0U);
  EXPECT_EQ(v, 0x03U);
  // Fault reset on the rising edge of bit 7: error reset EMCY, switch on disabled.
  ASSERT_EQ(rig.write(1, 0x6040, 0, 0x80, 2), 0U);
  EXPECT_EQ(rig.net->by_node(1)->state(), S::kSwitchOnDisabled);
  out = rig.take();
  ASSERT_EQ(rig.read(1, 0x1001, 0, v), 0U);
  EXPECT_EQ(v, 0U);
}

TEST(Cia402Drive, InjectedEmcyAndFaultCommands) {
  Rig rig;
  SlcanAdapter adapter(1);
  FaultCommand c;
  std::string err;
  ASSERT_TRUE(parse_fault_command("emcy 2 0x4210", c, err)) << err;
  EXPECT_EQ(apply_fault(c, *rig.net, adapter, rig.now), "ok emcy 2 0x4210");
  auto out = rig.take();
  const can::CanFrame* e = find_id(out, 0x082);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->data[0], 0x10);
  EXPECT_EQ(e->data[1], 0x42);
  EXPECT_EQ(e->data[2], 0x09);  // generic + temperature
  ASSERT_TRUE(parse_fault_command("drive-fault 3", c, err));
  EXPECT_EQ(apply_fault(c, *rig.net, adapter, rig.now), "ok drive-fault 3 0x2310");
  EXPECT_EQ(count_id(rig.take(), 0x083), 1);
  ASSERT_TRUE(parse_fault_command("silent 1", c, err));
  apply_fault(c, *rig.net, adapter, rig.now);
  std::uint32_t v = 0;
  EXPECT_EQ(rig.read(1, 0x1000, 0, v), 0xFFFF'FFFFU);
  ASSERT_TRUE(parse_fault_command("clear", c, err));
  apply_fault(c, *rig.net, adapter, rig.now);
  EXPECT_EQ(rig.read(1, 0x1000, 0, v), 0U);
  ASSERT_TRUE(parse_fault_command("silent 9", c, err));
  EXPECT_EQ(apply_fault(c, *rig.net, adapter, rig.now), "error: no drive with node id 9");
  EXPECT_FALSE(parse_fault_command("emcy 2", c, err));
  EXPECT_FALSE(parse_fault_command("corrupt 2", c, err));
  EXPECT_FALSE(parse_fault_command("explode", c, err));
  ScheduledFault f;
  ASSERT_TRUE(parse_fault_spec("heartbeat-stop:2@3.5", f, err)) << err;
  EXPECT_EQ(f.command.kind, FaultKind::kHeartbeatStop);
  EXPECT_EQ(f.command.node, 2);
  EXPECT_DOUBLE_EQ(f.at_s, 3.5);
  ASSERT_TRUE(parse_fault_spec("corrupt:0.01", f, err));
  EXPECT_DOUBLE_EQ(f.command.amount, 0.01);
  EXPECT_FALSE(parse_fault_spec("corrupt:0.01@-1", f, err));
}

/// Remaps TPDO1 to {6064h, 6041h} and RPDO1 to {6060h, 6040h, 607Ah} on node 1 over SDO.
void remap(Rig& rig) {
  ASSERT_EQ(rig.write(1, 0x1800, 1, 0x8000'0181U, 4), 0U);
  ASSERT_EQ(rig.write(1, 0x1A00, 0, 0, 1), 0U);
  ASSERT_EQ(rig.write(1, 0x1A00, 1, map_entry(0x6064, 0, 32), 4), 0U);
  ASSERT_EQ(rig.write(1, 0x1A00, 2, map_entry(0x6041, 0, 16), 4), 0U);
  ASSERT_EQ(rig.write(1, 0x1A00, 0, 2, 1), 0U);
  ASSERT_EQ(rig.write(1, 0x1800, 1, 0x181U, 4), 0U);
  ASSERT_EQ(rig.write(1, 0x1400, 1, 0x8000'0201U, 4), 0U);
  ASSERT_EQ(rig.write(1, 0x1600, 0, 0, 1), 0U);
  ASSERT_EQ(rig.write(1, 0x1600, 1, map_entry(0x6060, 0, 8), 4), 0U);
  ASSERT_EQ(rig.write(1, 0x1600, 2, map_entry(0x6040, 0, 16), 4), 0U);
  ASSERT_EQ(rig.write(1, 0x1600, 3, map_entry(0x607A, 0, 32), 4), 0U);
  ASSERT_EQ(rig.write(1, 0x1600, 0, 3, 1), 0U);
  ASSERT_EQ(rig.write(1, 0x1400, 1, 0x201U, 4), 0U);
  ASSERT_EQ(rig.write(1, 0x1801, 1, 0x8000'0281U, 4), 0U);  // TPDO2 off
}

can::CanFrame rpdo(std::int8_t mode, std::uint16_t cw, std::int32_t target) {
  const auto t = static_cast<std::uint32_t>(target);
  return frame(0x201, {static_cast<std::uint8_t>(mode), static_cast<std::uint8_t>(cw),
                       static_cast<std::uint8_t>(cw >> 8), static_cast<std::uint8_t>(t),
                       static_cast<std::uint8_t>(t >> 8), static_cast<std::uint8_t>(t >> 16),
                       static_cast<std::uint8_t>(t >> 24)});
}

TEST(Cia402Drive, GenericPdoMappingDrivesTheJointInCsp) {
  Rig rig;
  remap(rig);
  rig.nmt(NmtCommand::kStart, 0);
  auto out = rig.sync();
  const can::CanFrame* t = find_id(out, 0x181);
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->len, 6);
  EXPECT_EQ(count_id(out, 0x281), 0);
  const std::int32_t pos0 =
      static_cast<std::int32_t>(t->data[0] | (t->data[1] << 8) | (t->data[2] << 16) |
                                (static_cast<std::uint32_t>(t->data[3]) << 24));
  EXPECT_EQ(pos0, 0);  // x home = 0 mm
  EXPECT_EQ((t->data[4] | (t->data[5] << 8)) & 0x4F, 0x40);
  // RPDOs take effect at the SYNC: enable in csp, then ramp the target 2000 counts (2.4 mm).
  for (const std::uint16_t cw : {0x06, 0x07, 0x0F}) {
    rig.send(rpdo(op_mode::kCsp, cw, 0));
    rig.run_ms(1);
    rig.sync();
  }
  EXPECT_EQ(rig.net->by_node(1)->state(), S::kOperationEnabled);
  EXPECT_EQ(rig.net->by_node(1)->mode_display(), op_mode::kCsp);
  for (int i = 1; i <= 400; ++i) {
    rig.send(rpdo(op_mode::kCsp, 0x0F, std::min(i * 10, 2000)));
    rig.run_ms(1);
    out = rig.sync();
  }
  t = find_id(out, 0x181);
  ASSERT_NE(t, nullptr);
  const std::int32_t pos =
      static_cast<std::int32_t>(t->data[0] | (t->data[1] << 8) | (t->data[2] << 16) |
                                (static_cast<std::uint32_t>(t->data[3]) << 24));
  EXPECT_NEAR(pos, 2000, 20);
  const std::uint16_t s = static_cast<std::uint16_t>(t->data[4] | (t->data[5] << 8));
  EXPECT_EQ(s & 0x6F, 0x27);
  EXPECT_NE(s & sw::kTargetReached, 0);
  EXPECT_NEAR(rig.net->plant().true_position(0), 2000.0 / counts_per_ju(rig.net->drive(0).config()),
              0.05);
  // A short RPDO is not processed: EMCY 8210h.
  rig.send(frame(0x201, {8, 0x0F}));
  EXPECT_EQ(count_id(rig.sync(), 0x081), 1);
}

// The drive's plant runs on its own 1 ms grid; the master's SYNC falls anywhere between two
// grid points. Whatever the phase, CSP tracking of a ramp lags by the interpolation period and
// the plant's own small lag, never by tens of periods.
TEST(Cia402Drive, CspTrackingLagDoesNotDependOnTheSyncPhase) {
  constexpr int kCountsPerCycle = 20;
  std::vector<double> lags;
  for (const std::int64_t phase_ns : {20'000, 250'000, 500'000, 750'000, 980'000}) {
    Rig rig;
    remap(rig);
    rig.nmt(NmtCommand::kStart, 0);
    for (const std::uint16_t cw : {0x06, 0x07, 0x0F}) {
      rig.send(rpdo(op_mode::kCsp, cw, 0));
      rig.run_ms(1);
      rig.sync();
    }
    ASSERT_EQ(rig.net->by_node(1)->state(), S::kOperationEnabled);
    const std::int64_t t0 = rig.now;
    std::int32_t target = 0;
    for (int k = 1; k <= 300; ++k) {
      rig.now = t0 + k * 1'000'000 + phase_ns;
      target = k * kCountsPerCycle;
      rig.send(rpdo(op_mode::kCsp, 0x0F, target));
      rig.sync();
    }
    const double cpj = counts_per_ju(rig.net->drive(0).config());
    const double lag_counts = target - rig.net->plant().true_position(0) * cpj;
    std::printf("SYNC phase %lld us: lag %.1f counts\n", static_cast<long long>(phase_ns / 1000),
                lag_counts);
    lags.push_back(lag_counts);
  }
  const auto [lo, hi] = std::minmax_element(lags.begin(), lags.end());
  EXPECT_GT(*lo, 0.0);  // the plant trails the target
  // The interpolation period, up to one period of sampling phase, the plant's own lag.
  EXPECT_LT(*hi, 4.0 * kCountsPerCycle);
  EXPECT_LT(*hi - *lo, 1.5 * kCountsPerCycle);  // the phase moves it by one period at most
}

TEST(Cia402Drive, DisabledDriveDoesNotMove) {
  Rig rig;
  rig.nmt(NmtCommand::kStart, 0);
  ASSERT_EQ(rig.write(1, 0x6060, 0, op_mode::kCsp, 1), 0U);
  for (int i = 0; i < 200; ++i) {
    rig.send(rpdo(op_mode::kCsp, 0x06, 5000));  // ready to switch on: no power
    rig.run_ms(1);
    rig.sync();
  }
  EXPECT_NEAR(rig.net->plant().true_position(0), 0.0, 1e-9);
}

TEST(Cia402Drive, CsvIntegratesTheTargetVelocity) {
  Rig rig;
  enable(rig, op_mode::kCsv);
  const double cpj = counts_per_ju(rig.net->drive(0).config());
  ASSERT_EQ(rig.write(1, 0x60FF, 0, static_cast<std::uint32_t>(std::lround(10.0 * cpj)), 4), 0U);
  rig.run_ms(500);  // 10 mm/s for 0.5 s
  EXPECT_NEAR(rig.net->plant().true_position(0), 5.0, 0.5);
  std::uint32_t v = 0;
  ASSERT_EQ(rig.read(1, 0x606C, 0, v), 0U);
  EXPECT_NEAR(static_cast<std::int32_t>(v) / cpj, 10.0, 1.0);
}

TEST(Cia402Drive, CstOnATorquePlant) {
  Rig rig(true);
  std::uint32_t v = 0;
  EXPECT_EQ(rig.write(1, 0x6060, 0, op_mode::kCsp, 1), abort_code::kValueRange);
  enable(rig, op_mode::kCst);
  ASSERT_EQ(rig.write(1, 0x6071, 0, 200, 2), 0U);  // 20 % of rated: 50 N
  rig.run_ms(100);
  EXPECT_GT(rig.net->plant().true_velocity(0), 1.0);
  ASSERT_EQ(rig.read(1, 0x6077, 0, v), 0U);
  EXPECT_NEAR(static_cast<std::int16_t>(v), 200, 3);
}

TEST(Cia402Drive, HomingHereSetsTheCurrentPositionAsHome) {
  Rig rig;
  enable(rig, op_mode::kCsv);
  const double cpj = counts_per_ju(rig.net->drive(0).config());
  ASSERT_EQ(rig.write(1, 0x60FF, 0, static_cast<std::uint32_t>(std::lround(10.0 * cpj)), 4), 0U);
  rig.run_ms(300);
  ASSERT_EQ(rig.write(1, 0x60FF, 0, 0, 4), 0U);
  rig.run_ms(100);
  ASSERT_EQ(rig.write(1, 0x6098, 0, 35, 1), 0U);
  ASSERT_EQ(rig.write(1, 0x6060, 0, op_mode::kHoming, 1), 0U);
  ASSERT_EQ(rig.write(1, 0x6040, 0, 0x1F, 2), 0U);  // start
  rig.run_ms(10);
  EXPECT_EQ(statusword(rig, 1) & (sw::kOpMode12 | sw::kOpMode13), 0);
  rig.run_ms(60);
  const std::uint16_t s = statusword(rig, 1);
  EXPECT_NE(s & sw::kOpMode12, 0);
  EXPECT_NE(s & sw::kTargetReached, 0);
  EXPECT_EQ(s & sw::kOpMode13, 0);
  std::uint32_t v = 0;
  ASSERT_EQ(rig.read(1, 0x6064, 0, v), 0U);
  EXPECT_NEAR(static_cast<std::int32_t>(v), 0, 3);
  EXPECT_GT(rig.net->plant().true_position(0), 2.0);
}

TEST(Cia402Drive, HomingSearchMovesThenHomes) {
  Rig rig;
  enable(rig, op_mode::kHoming, 2);
  ASSERT_EQ(rig.write(2, 0x6098, 0, 1, 1), 0U);
  ASSERT_EQ(rig.write(2, 0x6040, 0, 0x1F, 2), 0U);
  rig.run_ms(300);
  EXPECT_NE(statusword(rig, 2) & sw::kOpMode12, 0);
  EXPECT_LT(rig.net->plant().true_position(1), -0.2);  // it moved towards the negative end
  // An invalid method is a homing error.
  ASSERT_EQ(rig.write(2, 0x6040, 0, 0x0F, 2), 0U);
  ASSERT_EQ(rig.write(2, 0x6098, 0, 99, 1), 0U);
  ASSERT_EQ(rig.write(2, 0x6040, 0, 0x1F, 2), 0U);
  rig.run_ms(5);
  EXPECT_NE(statusword(rig, 2) & sw::kOpMode13, 0);
}

TEST(Cia402Drive, HomingSearchOnATorquePlantIsAnError) {
  Rig rig(true);
  enable(rig, op_mode::kHoming);
  ASSERT_EQ(rig.write(1, 0x6098, 0, 17, 1), 0U);
  ASSERT_EQ(rig.write(1, 0x6040, 0, 0x1F, 2), 0U);
  rig.run_ms(5);
  EXPECT_NE(statusword(rig, 1) & sw::kOpMode13, 0);
}

}  // namespace
}  // namespace sonoservo::host::sim_drives::test
