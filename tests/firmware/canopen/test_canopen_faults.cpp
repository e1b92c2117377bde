// Start-up failures named precisely, and the cyclic watchdogs: heartbeat, TPDO, NMT state,
// EMCY, drive fault and fault reset.
#include <gtest/gtest.h>

#include "canopen/canopen_bus.hpp"
#include "scripted_drive.hpp"
#include "sonoservo/protocol/types.hpp"

namespace sonoservo::canopen {
namespace {

using test::World;
constexpr std::int64_t kMs = 1'000'000;
constexpr std::uint32_t bit(protocol::FaultCode c) {
  return 1U << static_cast<unsigned>(c);
}

fw::Board three() {
  return test::make_board(
      {fw::DriveMode::kPosition, fw::DriveMode::kPosition, fw::DriveMode::kPosition});
}

TEST(CanopenStartup, BootTimeoutNamesTheMissingNode) {
  World w(three());
  w.drives[1]->send_bootup = false;
  std::string err;
  const std::int64_t t0 = w.now;
  ASSERT_FALSE(w.init(err));
  EXPECT_EQ(err, "canopen: no boot-up within 2000 ms from joint 1 'y' (node 2) on mem:test");
  EXPECT_LE(w.now - t0, 2'000 * kMs + 2 * kMs);
}

TEST(CanopenStartup, SdoAbortNamesNodeObjectAndReason) {
  World w(three());
  w.drives[2]->abort_on[(0x1600U << 8) | 2] = 0x0604'0041;
  std::string err;
  ASSERT_FALSE(w.init(err));
  EXPECT_EQ(err,
            "canopen: joint 2 'z' (node 3): node 3: SDO write 0x1600:02 refused: object cannot be "
            "mapped to the PDO (0x06040041)");
}

TEST(CanopenStartup, SdoTimeout) {
  World w(three());
  w.drives[0]->answer_sdo = false;
  std::string err;
  ASSERT_FALSE(w.init(err));
  EXPECT_EQ(err,
            "canopen: joint 0 'x' (node 1): node 1: SDO read 0x1000:00 timed out after 100 ms (no "
            "answer)");
  ASSERT_EQ(w.drives[0]->aborts_received.size(), 0U);  // it ignores everything, even aborts
}

TEST(CanopenStartup, OptionalObjectsMayBeMissingAndDeviceTypeIsChecked) {
  World w(three());
  w.drives[0]->abort_on[(0x1006U << 8) | 0] = 0x0602'0000;
  w.drives[1]->set(0x1000, 0, 0x0000'0191, 4);  // CiA 401 I/O module
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  EXPECT_EQ(w.bus.warnings(),
            "canopen: cyclic bus load 119 % at worst-case stuffing (1189 of 1000 bit times per "
            "SYNC): use a SYNC divider, a slower TPDO2 or a faster bus\n"
            "joint 0 'x' (node 1): optional node 1: SDO write 0x1006:00 refused: object does not "
            "exist in the object dictionary (0x06020000)\n"
            "joint 1 'y' (node 2): device type 0x00000191 is not a CiA 402 drive (low word 0x0192 "
            "expected)\n");
}

TEST(CanopenStartup, TorqueModeNeedsTheRatedTorque) {
  World w(test::make_board({fw::DriveMode::kTorque}));
  w.drives[0]->abort_on[(0x6076U << 8) | 0] = 0x0602'0000;
  std::string err;
  ASSERT_FALSE(w.init(err));
  EXPECT_EQ(err,
            "canopen: joint 0 'x' (node 1): the rated torque 6076h is needed in torque mode: node "
            "1: SDO read 0x6076:00 refused: object does not exist in the object dictionary "
            "(0x06020000)");
}

TEST(CanopenStartup, BadNodeIdsAndClosedTransport) {
  fw::Board b = three();
  b.joints[2].bus_node_id = 2;
  World w(b);
  std::string err;
  ASSERT_FALSE(w.init(err));
  EXPECT_EQ(err, "canopen: joint 2 'z' (node 2): node id must be 1 … 127 and unique");
  World w3(three());
  w3.board.canopen.heartbeat_producer_ns = 15'000'000;  // watchdog 20 ms: too slow
  ASSERT_FALSE(w3.init(err));
  EXPECT_EQ(err,
            "canopen: heartbeat_producer (15000 us) must be at least 1 ms and at most half of "
            "watchdogs.drive_heartbeat (20000 us)");
  World w2(three());
  w2.transport.bus_state = can::BusState::kClosed;
  ASSERT_FALSE(w2.init(err));
  EXPECT_EQ(err, "canopen: mem:test is not open");
}

TEST(CanopenWatchdog, HeartbeatTimeoutWithinTimeoutPlusOneCycle) {
  World w(three());
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  for (int k = 0; k < 10; ++k) w.cycle();
  ASSERT_EQ(w.bus.fault_bits(), 0U);
  // Silence node 2's heartbeat right after it sent one: the last one is at most 5 ms old.
  w.drives[1]->heartbeat = false;
  const std::int64_t stop = w.now;
  int cycles = 0;
  while (w.bus.fault_bits() == 0 && cycles < 100) {
    w.cycle();
    ++cycles;
  }
  constexpr std::uint32_t kHb = bit(protocol::FaultCode::kDriveHeartbeat);
  EXPECT_EQ(w.bus.fault_bits(), kHb);
  EXPECT_EQ(w.bus.fault_joint(), 1);
  // Detected no later than the timeout (20 ms) + one cycle after the silence began.
  EXPECT_LE(w.now - stop, 20 * kMs + 2 * kMs);
  EXPECT_EQ(w.bus.fault_message(), "joint 1 'y' (node 2): no heartbeat for 21 ms");
  EXPECT_FALSE(w.feedback[1].alive);
  EXPECT_TRUE(w.feedback[0].alive);
  // It comes back: the fault clears (the controller latches its own copy).
  w.drives[1]->heartbeat = true;
  w.cycle();
  w.cycle();
  EXPECT_EQ(w.bus.fault_bits(), 0U);
  EXPECT_TRUE(w.feedback[1].alive);
}

TEST(CanopenWatchdog, MissingTpdoMarksTheJointDead) {
  World w(three());
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  w.cycle();
  w.drives[0]->send_tpdos = false;
  for (int k = 0; k < 22; ++k) w.cycle();
  EXPECT_EQ(w.bus.fault_bits(), bit(protocol::FaultCode::kDriveHeartbeat));
  EXPECT_EQ(w.bus.fault_joint(), 0);
  EXPECT_EQ(w.bus.fault_message(), "joint 0 'x' (node 1): no TPDO for 21 ms");
  EXPECT_FALSE(w.feedback[0].alive);
}

TEST(CanopenWatchdog, NmtStateOtherThanOperational) {
  World w(three());
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  w.cycle();
  w.drives[2]->nmt = 0x7F;  // fell back to pre-operational (no more PDOs either)
  for (int k = 0; k < 6; ++k) w.cycle();
  EXPECT_NE(w.bus.fault_bits() & bit(protocol::FaultCode::kDriveHeartbeat), 0U);
  EXPECT_EQ(w.bus.fault_joint(), 2);
  EXPECT_EQ(w.bus.fault_message(),
            "joint 2 'z' (node 3): NMT state pre-operational (expected operational)");
  EXPECT_FALSE(w.feedback[2].alive);
}

TEST(CanopenWatchdog, NmtStopAndPreOperationalAtShutdown) {
  World w(three());
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  w.cycle();
  w.bus.disable();
  w.cycle();
  ASSERT_TRUE(w.bus.send_nmt(NmtCommand::kPreOperational));
  for (int k = 0; k < 6; ++k) w.cycle();
  for (const auto& d : w.drives) EXPECT_EQ(d->nmt, 0x7F);
  EXPECT_EQ(w.bus.fault_message(),
            "joint 0 'x' (node 1): NMT state pre-operational (expected operational)");
  ASSERT_TRUE(w.bus.send_nmt(NmtCommand::kStop));
  w.cycle();
  for (const auto& d : w.drives) EXPECT_EQ(d->nmt, 0x04);
  ASSERT_TRUE(w.bus.send_nmt(NmtCommand::kStart));
  for (int k = 0; k < 6; ++k) w.cycle();
  for (const auto& d : w.drives) EXPECT_EQ(d->nmt, 0x05);
  EXPECT_EQ(w.bus.fault_bits(), 0U);
}

TEST(CanopenWatchdog, EmcyIsLatchedWithItsDecodedText) {
  World w(three());
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  w.cycle();
  can::CanFrame f;
  f.id = 0x082;
  f.len = 8;
  f.data = {0x10, 0x23, 0x03, 0xDE, 0xAD, 0xBE, 0xEF, 0x01};
  w.transport.to_master.push(f);
  w.cycle();
  EXPECT_EQ(w.bus.fault_bits(), bit(protocol::FaultCode::kDriveEmergency));
  EXPECT_EQ(w.bus.fault_joint(), 1);
  EXPECT_EQ(w.bus.fault_message(),
            "joint 1 'y' (node 2): EMCY 0x2310 continuous over-current, error register 0x03 "
            "(generic), data DE AD BE EF 01");
  // Error reset (0x0000) clears nothing by itself.
  f.data = {0, 0, 0, 0, 0, 0, 0, 0};
  w.transport.to_master.push(f);
  w.cycle();
  EXPECT_EQ(w.bus.fault_bits(), bit(protocol::FaultCode::kDriveEmergency));
  // enable() is the fault reset: the latch goes.
  w.bus.enable();
  w.cycle();
  EXPECT_EQ(w.bus.fault_bits(), 0U);
  EXPECT_EQ(w.bus.master().counters().emcy_received, 2U);
}

TEST(CanopenWatchdog, DriveFaultAndFaultReset) {
  World w(three());
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  ASSERT_GT(w.enable(), 0);
  w.drives[0]->fault();
  w.cycle();
  w.cycle();
  EXPECT_FALSE(w.bus.enabled());
  EXPECT_NE(w.bus.fault_bits() & bit(protocol::FaultCode::kDriveFault), 0U);
  EXPECT_EQ(w.bus.fault_message(), "joint 0 'x' (node 1): drive in fault");
  EXPECT_TRUE(w.feedback[0].fault);
  // No automatic fault reset: the drive stays in fault until the controller asks again.
  w.board.canopen.enable_timeout_ns = 50 * kMs;
  for (int k = 0; k < 100; ++k) w.cycle();
  EXPECT_EQ(w.drives[0]->statusword & 0x4F, 0x08);
  // enable() again: fault reset on a rising edge of bit 7, then the normal sequence, with a
  // fresh enable timeout.
  w.drives[0]->controlwords.clear();
  w.bus.enable();
  w.cycle();
  EXPECT_EQ(w.bus.fault_bits() & ~bit(protocol::FaultCode::kDriveFault), 0U);
  EXPECT_EQ(w.bus.fault_message(), "joint 0 'x' (node 1): drive in fault");
  ASSERT_GT(w.enable(), 0);
  std::vector<std::uint16_t> seen;
  for (const std::uint16_t cw : w.drives[0]->controlwords) {
    if (seen.empty() || seen.back() != cw) seen.push_back(cw);
  }
  ASSERT_GE(seen.size(), 4U);
  EXPECT_EQ(seen[0], 0x80);
  EXPECT_EQ((std::vector<std::uint16_t>(seen.end() - 3, seen.end())),
            (std::vector<std::uint16_t>{0x06, 0x07, 0x0F}));
  EXPECT_EQ(w.bus.fault_bits(), 0U);
}

TEST(CanopenWatchdog, EnableTimeout) {
  World w(three());
  w.board.canopen.enable_timeout_ns = 10 * kMs;
  std::string err;
  ASSERT_TRUE(w.init(err)) << err;
  w.drives[2]->send_tpdos = false;  // its state never changes for the master
  w.drives[2]->heartbeat = true;
  w.bus.enable();
  for (int k = 0; k < 12; ++k) w.cycle();
  EXPECT_NE(w.bus.fault_bits() & bit(protocol::FaultCode::kDriveFault), 0U);
  EXPECT_EQ(w.bus.fault_joint(), 2);
  EXPECT_EQ(w.bus.fault_message(),
            "joint 2 'z' (node 3): not in operation enabled after 10 ms (state: switch-on "
            "disabled)");
}

}  // namespace
}  // namespace sonoservo::canopen
