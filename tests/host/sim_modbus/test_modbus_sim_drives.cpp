// The simulated Modbus drives seen through a plain libmodbus client over loopback TCP: the
// register map, drive behaviour (enable, modes, fault reset), refused writes, and each injected
// fault. Waits are bounded; time bounds are generous.
#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <string>
#include <thread>

#include "board/board_loader.hpp"
#include "modbus/drive_register_map.hpp"
#include "sim_modbus/modbus_sim_drives.hpp"

namespace sonoservo::host {
namespace {

namespace mb = fw::modbus;

fw::Board sim3() {
  fw::Board b;
  std::string err;
  EXPECT_TRUE(fw::load_board(std::string(SONOSERVO_BOARDS_DIR) + "/sim3.yaml", b, err)) << err;
  return b;
}

void sleep_ms(int ms) {
  std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

struct Client {
  explicit Client(std::uint16_t port) {
    ctx = modbus_new_tcp("127.0.0.1", port);
    modbus_set_response_timeout(ctx, 0, 100'000);
    ok = modbus_connect(ctx) == 0;
  }
  ~Client() {
    modbus_close(ctx);
    modbus_free(ctx);
  }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  mb::DriveStatus status(int unit, fw::WordOrder order = fw::WordOrder::kHighFirst) {
    mb::StatusRegisters r{};
    modbus_set_slave(ctx, unit);
    EXPECT_EQ(modbus_read_registers(ctx, mb::kStatusStart, mb::kStatusCount, r.data()),
              mb::kStatusCount)
        << modbus_strerror(errno);
    return mb::decode_status(r, order);
  }
  int command(int unit, const mb::DriveCommand& c,
              fw::WordOrder order = fw::WordOrder::kHighFirst) {
    const auto r = mb::encode_command(c, order);
    modbus_set_slave(ctx, unit);
    return modbus_write_registers(ctx, mb::kCommandStart, mb::kCommandCount, r.data());
  }

  modbus_t* ctx = nullptr;
  bool ok = false;
};

struct Server {
  explicit Server(const fw::Board& board, fw::WordOrder order = fw::WordOrder::kHighFirst)
      : drives(board, config(order)) {
    std::string err;
    started = drives.start(err);
    EXPECT_TRUE(started) << err;
  }
  static ModbusSimConfig config(fw::WordOrder order) {
    ModbusSimConfig c;
    c.listen = "127.0.0.1:0";
    c.word_order = order;
    return c;
  }
  ModbusSimDrives drives;
  bool started = false;
};

mb::DriveCommand position_command(const fw::JointConfig& j, double q, bool enable) {
  mb::DriveCommand c;
  c.control = enable ? mb::control_bits::kEnable : 0;
  c.mode = mb::mode_code(j.drive_mode);
  c.target_position_counts = mb::ju_to_counts(j, q);
  return c;
}

TEST(SimModbus, StatusBlockShowsAReadyDriveAtHome) {
  const fw::Board b = sim3();
  Server s(b);
  ASSERT_TRUE(s.started);
  EXPECT_NE(s.drives.port(), 0);
  Client c(s.drives.port());
  ASSERT_TRUE(c.ok);
  for (int unit = 1; unit <= 3; ++unit) {
    const auto st = c.status(unit);
    EXPECT_TRUE(st.status & mb::status_bits::kReady);
    EXPECT_FALSE(st.status & mb::status_bits::kEnabled);
    EXPECT_FALSE(st.status & mb::status_bits::kFault);
    EXPECT_EQ(st.fault_code, 0);
    const auto& j = b.joints[static_cast<std::size_t>(unit - 1)];
    EXPECT_EQ(st.actual_position_counts,
              mb::ju_to_counts(j, b.home(static_cast<Eigen::Index>(unit - 1))));
  }
  EXPECT_GE(s.drives.requests_served(), 3U);
}

TEST(SimModbus, EnableAndTargetMoveThePlantAndReadBack) {
  const fw::Board b = sim3();
  Server s(b);
  Client c(s.drives.port());
  ASSERT_TRUE(c.ok);
  const auto cmd = position_command(b.joints[0], 5.0, true);
  ASSERT_EQ(c.command(1, cmd), mb::kCommandCount) << modbus_strerror(errno);
  // The command block reads back as written.
  mb::CommandRegisters back{};
  modbus_set_slave(c.ctx, 1);
  ASSERT_EQ(modbus_read_registers(c.ctx, 0, mb::kCommandCount, back.data()), mb::kCommandCount);
  EXPECT_EQ(mb::decode_command(back, fw::WordOrder::kHighFirst), cmd);
  bool reached = false;
  for (int k = 0; k < 200 && !reached; ++k) {
    sleep_ms(5);
    const auto st = c.status(1);
    EXPECT_TRUE(st.status & mb::status_bits::kEnabled);
    reached = (st.status & mb::status_bits::kTargetReached) != 0 &&
              (st.status & mb::status_bits::kMoving) == 0;
  }
  EXPECT_TRUE(reached);
  EXPECT_NEAR(s.drives.true_position(0), 5.0, 0.15);
  EXPECT_NEAR(s.drives.true_position(1), 0.0, 1e-9);  // other units untouched
  // Disabling: enabled bit drops, the plant stays.
  ASSERT_EQ(c.command(1, position_command(b.joints[0], 5.0, false)), mb::kCommandCount);
  sleep_ms(5);
  EXPECT_FALSE(c.status(1).status & mb::status_bits::kEnabled);
}

TEST(SimModbus, WritesOutsideTheCommandBlockOrWithAWrongModeAreRefused) {
  const fw::Board b = sim3();
  Server s(b);
  Client c(s.drives.port());
  modbus_set_slave(c.ctx, 2);
  EXPECT_EQ(modbus_write_register(c.ctx, mb::reg::kStatus, 1), -1);
  EXPECT_EQ(errno, EMBXILADD);
  const std::array<std::uint16_t, 8> eight{};
  EXPECT_EQ(modbus_write_registers(c.ctx, 0, 8, eight.data()), -1);  // 0..7 crosses the block
  EXPECT_EQ(errno, EMBXILADD);
  EXPECT_EQ(modbus_write_register(c.ctx, mb::reg::kMode, 3), -1);  // torque on a position drive
  EXPECT_EQ(errno, EMBXILVAL);
  std::array<std::uint16_t, 4> r{};
  EXPECT_EQ(modbus_read_registers(c.ctx, 21, 4, r.data()), -1);  // past register 22
  EXPECT_EQ(errno, EMBXILADD);
  EXPECT_EQ(modbus_write_register(c.ctx, mb::reg::kMode, 1), 1);  // the right mode is fine
  modbus_set_slave(c.ctx, 7);                                     // no such drive
  EXPECT_EQ(modbus_read_registers(c.ctx, 16, 1, r.data()), -1);
  EXPECT_EQ(errno, EMBXGTAR);
  // Four refused by the drive model; the read past 22 is refused by libmodbus itself.
  EXPECT_EQ(s.drives.requests_refused(), 4U);
}

TEST(SimModbus, LowFirstWordOrder) {
  const fw::Board b = sim3();
  Server s(b, fw::WordOrder::kLowFirst);
  Client c(s.drives.port());
  std::array<std::uint16_t, 2> r{};
  modbus_set_slave(c.ctx, 3);
  ASSERT_EQ(modbus_read_registers(c.ctx, mb::reg::kActualPosition, 2, r.data()), 2);
  const std::int32_t counts = mb::ju_to_counts(b.joints[2], 100.0);  // z at home
  EXPECT_EQ(r[0], static_cast<std::uint16_t>(counts & 0xFFFF));
  EXPECT_EQ(r[1], static_cast<std::uint16_t>(counts >> 16));
}

TEST(SimModbus, VelocityAndTorqueModes) {
  fw::Board b = sim3();
  b.joints[0].drive_mode = fw::DriveMode::kVelocity;
  b.joints[1].drive_mode = fw::DriveMode::kTorque;
  Server s(b);
  Client c(s.drives.port());
  mb::DriveCommand v;
  v.control = mb::control_bits::kEnable;
  v.mode = mb::ModeCode::kVelocity;
  v.target_velocity_counts_s = mb::ju_to_counts(b.joints[0], 20.0);  // 20 mm/s
  ASSERT_EQ(c.command(1, v), mb::kCommandCount);
  mb::DriveCommand t;
  t.control = mb::control_bits::kEnable;
  t.mode = mb::ModeCode::kTorque;
  t.target_torque_permille = 100;  // 20 N on a 1.5 kg axis with 4 N friction
  ASSERT_EQ(c.command(2, t), mb::kCommandCount);
  sleep_ms(200);
  v.target_velocity_counts_s = 0;
  t.target_torque_permille = 0;
  ASSERT_EQ(c.command(1, v), mb::kCommandCount);
  ASSERT_EQ(c.command(2, t), mb::kCommandCount);
  // ≈ 4 mm at 20 mm/s over 200 ms (loose: the real time between the writes varies).
  EXPECT_GT(s.drives.true_position(0), 2.0);
  EXPECT_LT(s.drives.true_position(0), 12.0);
  EXPECT_GT(s.drives.true_position(1), 1.0);
}

TEST(SimModbus, SilentUnitTimesOutOthersStillAnswer) {
  const fw::Board b = sim3();
  Server s(b);
  Client c(s.drives.port());
  s.drives.inject(ModbusSimFault::kSilent, 1);
  std::array<std::uint16_t, 1> r{};
  modbus_set_slave(c.ctx, 2);
  EXPECT_EQ(modbus_read_registers(c.ctx, 16, 1, r.data()), -1);
  EXPECT_EQ(errno, ETIMEDOUT);
  modbus_set_slave(c.ctx, 1);
  EXPECT_EQ(modbus_read_registers(c.ctx, 16, 1, r.data()), 1);
  s.drives.inject(ModbusSimFault::kNone, 0);
  modbus_set_slave(c.ctx, 2);
  EXPECT_EQ(modbus_read_registers(c.ctx, 16, 1, r.data()), 1);
}

TEST(SimModbus, InjectedExceptionAndDelay) {
  const fw::Board b = sim3();
  Server s(b);
  Client c(s.drives.port());
  s.drives.inject(ModbusSimFault::kException, 0, 6);
  std::array<std::uint16_t, 1> r{};
  modbus_set_slave(c.ctx, 1);
  EXPECT_EQ(modbus_read_registers(c.ctx, 16, 1, r.data()), -1);
  EXPECT_EQ(errno, EMBXSBUSY);
  s.drives.inject(ModbusSimFault::kNone, 0);
  s.drives.inject(ModbusSimFault::kDelay, 0, 30);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(modbus_read_registers(c.ctx, 16, 1, r.data()), 1);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(29));
  s.drives.inject(ModbusSimFault::kNone, 0);
}

TEST(SimModbus, DisconnectOnceThenAcceptsAgain) {
  const fw::Board b = sim3();
  Server s(b);
  auto c = std::make_unique<Client>(s.drives.port());
  std::array<std::uint16_t, 1> r{};
  modbus_set_slave(c->ctx, 1);
  ASSERT_EQ(modbus_read_registers(c->ctx, 16, 1, r.data()), 1);
  s.drives.inject(ModbusSimFault::kDisconnect, 0);
  sleep_ms(20);
  EXPECT_EQ(modbus_read_registers(c->ctx, 16, 1, r.data()), -1);
  c = std::make_unique<Client>(s.drives.port());
  ASSERT_TRUE(c->ok);
  modbus_set_slave(c->ctx, 1);
  EXPECT_EQ(modbus_read_registers(c->ctx, 16, 1, r.data()), 1);
}

TEST(SimModbus, DriveFaultAndResetOnTheRisingEdge) {
  const fw::Board b = sim3();
  Server s(b);
  Client c(s.drives.port());
  auto cmd = position_command(b.joints[2], 100.0, true);
  ASSERT_EQ(c.command(3, cmd), mb::kCommandCount);
  sleep_ms(5);
  s.drives.inject(ModbusSimFault::kDriveFault, 2, 0x5441);
  sleep_ms(5);
  auto st = c.status(3);
  EXPECT_TRUE(st.status & mb::status_bits::kFault);
  EXPECT_FALSE(st.status & mb::status_bits::kEnabled);
  EXPECT_FALSE(st.status & mb::status_bits::kReady);
  EXPECT_EQ(st.fault_code, 0x5441);
  // Enable alone does not clear it; a rising edge of fault reset does.
  ASSERT_EQ(c.command(3, cmd), mb::kCommandCount);
  EXPECT_TRUE(c.status(3).status & mb::status_bits::kFault);
  cmd.control |= mb::control_bits::kFaultReset;
  ASSERT_EQ(c.command(3, cmd), mb::kCommandCount);
  st = c.status(3);
  EXPECT_FALSE(st.status & mb::status_bits::kFault);
  EXPECT_EQ(st.fault_code, 0);
  sleep_ms(5);
  EXPECT_TRUE(c.status(3).status & mb::status_bits::kEnabled);
}

TEST(SimModbus, StopIsIdempotentAndClosesTheServer) {
  const fw::Board b = sim3();
  Server s(b);
  const std::uint16_t port = s.drives.port();
  s.drives.stop();
  s.drives.stop();
  Client c(port);
  EXPECT_FALSE(c.ok);
}

}  // namespace
}  // namespace sonoservo::host
