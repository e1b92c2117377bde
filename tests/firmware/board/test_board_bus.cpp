// Board files' bus sections (`canopen:`, `modbus:`) and velocity drives: values and defaults,
// and refused values with FILE:LINE:COLUMN: FIELD.PATH in the message.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "board/board.hpp"
#include "board/board_loader.hpp"

namespace sonoservo::fw {
namespace {

constexpr std::int64_t kMs = 1'000'000;

std::string sim3_text() {
  std::ifstream f(std::string(SONOSERVO_BOARDS_DIR) + "/sim3.yaml");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// sim3 with `extra` appended at the top level; "" when it loads, else the error.
std::string load_with(const std::string& extra, Board& b) {
  std::string error;
  if (load_board_from_string(sim3_text() + extra, "b.yaml", b, error)) return "";
  return error;
}

TEST(BoardBus, DefaultsWithoutSections) {
  Board b;
  ASSERT_EQ(load_with("", b), "");
  EXPECT_EQ(b.canopen.transport, CanTransportKind::kSlcan);
  EXPECT_EQ(b.canopen.bitrate_bps, 1'000'000U);
  EXPECT_EQ(b.canopen.homing, HomingKind::kNone);
  EXPECT_EQ(b.modbus.transport, ModbusTransport::kTcp);
  EXPECT_EQ(b.modbus.word_order, WordOrder::kHighFirst);
  EXPECT_EQ(b.modbus.rate_divider, 1U);
}

TEST(BoardBus, CanopenSectionRead) {
  Board b;
  ASSERT_EQ(load_with("canopen:\n  transport: socketcan\n  device: can1\n  bitrate: 500000\n"
                      "  sdo_timeout_ms: 50\n  boot_timeout_ms: 3000\n  enable_timeout_ms: 400\n"
                      "  heartbeat_producer_ms: 5\n  sync_divider: 2\n  tpdo2_every: 4\n"
                      "  homing: {method: drive, drive_method: 37, timeout_ms: 5000}\n",
                      b),
            "");
  EXPECT_EQ(b.canopen.transport, CanTransportKind::kSocketcan);
  EXPECT_EQ(b.canopen.device, "can1");
  EXPECT_EQ(b.canopen.bitrate_bps, 500'000U);
  EXPECT_EQ(b.canopen.sdo_timeout_ns, 50 * kMs);
  EXPECT_EQ(b.canopen.boot_timeout_ns, 3000 * kMs);
  EXPECT_EQ(b.canopen.enable_timeout_ns, 400 * kMs);
  EXPECT_EQ(b.canopen.heartbeat_producer_ns, 5 * kMs);
  EXPECT_EQ(b.canopen.sync_divider, 2);
  EXPECT_EQ(b.canopen.tpdo2_every, 4);
  EXPECT_EQ(b.canopen.homing, HomingKind::kDrive);
  EXPECT_EQ(b.canopen.homing_method, 37);
  EXPECT_EQ(b.canopen.homing_timeout_ns, 5000 * kMs);
}

TEST(BoardBus, ModbusSectionRead) {
  Board b;
  ASSERT_EQ(load_with("modbus:\n  transport: rtu\n  device: /dev/ttyUSB0\n  baud: 57600\n"
                      "  parity: even\n  stop_bits: 2\n  word_order: low_first\n"
                      "  timeout_ms: 15\n  reconnect_ms: 250\n  rate_divider: 4\n",
                      b),
            "");
  EXPECT_EQ(b.modbus.transport, ModbusTransport::kRtu);
  EXPECT_EQ(b.modbus.device, "/dev/ttyUSB0");
  EXPECT_EQ(b.modbus.baud, 57600U);
  EXPECT_EQ(b.modbus.parity, 'E');
  EXPECT_EQ(b.modbus.stop_bits, 2);
  EXPECT_EQ(b.modbus.word_order, WordOrder::kLowFirst);
  EXPECT_EQ(b.modbus.timeout_ns, 15 * kMs);
  EXPECT_EQ(b.modbus.reconnect_ns, 250 * kMs);
  EXPECT_EQ(b.modbus.rate_divider, 4U);
}

TEST(BoardBus, BadValuesNamed) {
  const int base_lines = [] {
    int n = 0;
    for (const char c : sim3_text()) n += c == '\n' ? 1 : 0;
    return n;
  }();
  std::string l2 = ":";
  l2.append(std::to_string(base_lines + 2));
  l2.push_back(':');
  struct Case {
    std::string extra;
    std::string expected;  // a substring of the error
  };
  const Case cases[] = {
      {"canopen:\n  transport: slcn\n",
       "14: canopen.transport: must be one of slcan, "
       "socketcan, gs_usb (got 'slcn') (did you mean "
       "'slcan'?)"},
      {"canopen:\n  bitrate: 300000\n", "canopen.bitrate: must be a CiA 301 bit rate"},
      {"canopen:\n  device: my tty\n", "canopen.device: no spaces or control characters"},
      {"canopen:\n  heartbeat_producer_ms: 15\n",
       "canopen.heartbeat_producer_ms: heartbeat_producer_ms (15) must be at most half of "
       "watchdogs.drive_heartbeat_ms (20)"},
      {"canopen:\n  homing: {method: none, drive_method: 35}\n",
       "canopen.homing.drive_method: not a field of homing method none"},
      {"canopen:\n  sdo_timeout_ms: 0\n", "canopen.sdo_timeout_ms: must be in [1, 10000] ms"},
      {"modbus:\n  parity: mark\n", "modbus.parity: must be one of none, even, odd"},
      {"modbus:\n  word_order: middle\n",
       "modbus.word_order: must be one of high_first, low_first"},
      {"modbus:\n  rate_divider: 0\n", "modbus.rate_divider: must be in [1, 1000]"},
      {"modbus:\n  colour: red\n", "modbus.colour: unknown key"},
  };
  for (const Case& c : cases) {
    Board b;
    const std::string error = load_with(c.extra, b);
    EXPECT_NE(error.find("b.yaml:"), std::string::npos) << c.extra;
    if (c.extra.find("slcn") != std::string::npos) {
      EXPECT_NE(error.find(l2), std::string::npos) << "line " << l2 << " in " << error;
    }
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.extra << "\n got: " << error;
  }
}

TEST(BoardBus, VelocityDriveNeedsItsGain) {
  std::string text = sim3_text();
  const std::string pos = "    drive: {mode: position}\n";
  const std::size_t at = text.find(pos);
  ASSERT_NE(at, std::string::npos);
  Board b;
  std::string error;
  std::string vel = text;
  vel.replace(at, pos.size(), "    drive: {mode: velocity, kp: 40}\n");
  ASSERT_TRUE(load_board_from_string(vel, "v.yaml", b, error)) << error;
  EXPECT_EQ(b.joints[0].drive_mode, DriveMode::kVelocity);
  EXPECT_DOUBLE_EQ(b.joints[0].gains.kp, 40.0);
  EXPECT_EQ(b.joints[1].drive_mode, DriveMode::kPosition);

  std::string no_gain = text;
  no_gain.replace(at, pos.size(), "    drive: {mode: velocity}\n");
  EXPECT_FALSE(load_board_from_string(no_gain, "v.yaml", b, error));
  EXPECT_NE(error.find("joints[0].drive.kp: required field missing"), std::string::npos) << error;
  std::string extra = text;
  extra.replace(at, pos.size(), "    drive: {mode: velocity, kp: 40, kd: 1}\n");
  EXPECT_FALSE(load_board_from_string(extra, "v.yaml", b, error));
  EXPECT_NE(error.find("joints[0].drive.kd: not a field of a velocity drive"), std::string::npos)
      << error;
}

}  // namespace
}  // namespace sonoservo::fw
