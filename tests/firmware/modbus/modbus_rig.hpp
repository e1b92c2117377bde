// Test rig: the sim3 board on Modbus TCP, its simulated Modbus drives on 127.0.0.1 (any free
// port), and a ModbusBus driven in 1 ms cycles on the real monotonic clock (the worker and the
// server run in real time). Every wait is bounded by a cycle count.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "board/board_loader.hpp"
#include "modbus/io/modbus_bus.hpp"
#include "sim_modbus/modbus_sim_drives.hpp"
#include "sonoservo/protocol/types.hpp"

namespace sonoservo::fw::modbus_test {

inline std::int64_t mono_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

inline constexpr std::uint32_t fault_bit(protocol::FaultCode c) {
  return 1U << static_cast<unsigned>(c);
}

struct RigOptions {
  WordOrder sim_order = WordOrder::kHighFirst;
  WordOrder bus_order = WordOrder::kHighFirst;
  std::int64_t timeout_ns = 20'000'000;
  std::int64_t reconnect_ns = 100'000'000;
  std::int64_t heartbeat_ns = 50'000'000;
  std::uint32_t rate_divider = 1;
  int io_priority = 0;  ///< the worker's SCHED_FIFO priority, 0: SCHED_OTHER
};

inline Board modbus_board(const RigOptions& o) {
  Board b;
  std::string err;
  EXPECT_TRUE(load_board(std::string(SONOSERVO_BOARDS_DIR) + "/sim3.yaml", b, err)) << err;
  b.bus = BusType::kModbus;
  b.modbus.transport = ModbusTransport::kTcp;
  b.modbus.word_order = o.bus_order;
  b.modbus.timeout_ns = o.timeout_ns;
  b.modbus.reconnect_ns = o.reconnect_ns;
  b.modbus.rate_divider = o.rate_divider;
  b.watchdogs.drive_heartbeat_ns = o.heartbeat_ns;
  return b;
}

struct Rig {
  explicit Rig(const RigOptions& o = {}) : board(modbus_board(o)) {
    host::ModbusSimConfig cfg;
    cfg.listen = "127.0.0.1:0";
    cfg.word_order = o.sim_order;
    sim = std::make_unique<host::ModbusSimDrives>(board, cfg);
    std::string err;
    started = sim->start(err);
    EXPECT_TRUE(started) << err;
    device = "127.0.0.1:" + std::to_string(sim->port());
    board.modbus.device.assign(device);
    bus = std::make_unique<ModbusBus>(board, o.io_priority);
  }
  ~Rig() {
    bus.reset();
    sim->stop();
  }

  bool init() {
    std::string err;
    const bool ok = bus->init(err);
    EXPECT_TRUE(ok) << err;
    if (ok) cycle();
    return ok;
  }

  /// One 1 ms control cycle with the commands in `cmd`.
  void cycle() {
    const std::int64_t now = mono_ns();
    bus->begin_cycle(now);
    bus->read(fb);
    bus->write(cmd);
    bus->end_cycle(now);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }

  /// Cycles until `pred()` holds (true) or `max_cycles` have passed (false).
  template <typename Pred>
  bool run_until(Pred pred, int max_cycles) {
    for (int k = 0; k < max_cycles; ++k) {
      cycle();
      if (pred()) return true;
    }
    return false;
  }

  void run(int cycles) {
    for (int k = 0; k < cycles; ++k) cycle();
  }

  /// Enables and waits (bounded) for enabled(), commands holding the feedback position.
  bool enable() {
    bus->enable();
    const bool ok = run_until(
        [&] {
          if (!bus->enabled()) {
            for (std::size_t i = 0; i < 3; ++i) cmd[i].position = fb[i].position;
          }
          return bus->enabled();
        },
        2000);
    return ok;
  }

  [[nodiscard]] bool has(protocol::FaultCode c) const {
    return (bus->fault_bits() & fault_bit(c)) != 0;
  }

  Board board;
  std::unique_ptr<host::ModbusSimDrives> sim;
  std::unique_ptr<ModbusBus> bus;
  std::string device;
  bool started = false;
  std::array<JointFeedback, 3> fb{};
  std::array<JointCommand, 3> cmd{};
};

}  // namespace sonoservo::fw::modbus_test
