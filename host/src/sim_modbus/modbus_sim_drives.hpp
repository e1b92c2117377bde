// Simulated Modbus position drives for `sonoservo sim drives --protocol modbus`: one libmodbus
// TCP server on loopback (or an RTU server on a tty) answering for every joint of a board, each
// joint a unit id (its node_id) with the register map of docs/buses.md, moved by the board's
// simulated plant (firmware/src/sim/sim_joints.hpp) in real time on a thread of its own.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "board/board.hpp"

namespace sonoservo::host {

// The board description's types, as the signatures below name them.
using fw::Board;
using fw::WordOrder;

struct ModbusSimConfig {
  std::string listen = "127.0.0.1:1502";  ///< TCP "host:port" (port 0: any free port)
  WordOrder word_order = WordOrder::kHighFirst;
  std::int64_t plant_step_ns = 1'000'000;  ///< plant integration period
};

/// Faults the simulated Modbus drives can be told to show (docs/buses.md).
enum class ModbusSimFault : std::uint8_t {
  kNone,        ///< clear every fault on the joint (joint index ignored for kNone: all joints)
  kSilent,      ///< requests to this unit id get no answer (the client times out)
  kException,   ///< requests to this unit id get an exception response (code in `value`)
  kDelay,       ///< answers are delayed by `value` ms (all units)
  kDisconnect,  ///< the server closes the connection once (the client must reconnect)
  kDriveFault,  ///< the drive trips: status fault bit set, fault code `value`, no torque
};

class ModbusSimDrives {
 public:
  /// `board` must have sim parameters on every joint (board.has_sim).
  ModbusSimDrives(const Board& board, ModbusSimConfig cfg);
  ~ModbusSimDrives();
  ModbusSimDrives(const ModbusSimDrives&) = delete;
  ModbusSimDrives& operator=(const ModbusSimDrives&) = delete;

  /// Binds the server and starts the serving/plant thread. False with `error` set.
  bool start(std::string& error);
  /// Stops the thread and closes the server (idempotent).
  void stop();
  /// The bound TCP port (after start()).
  [[nodiscard]] std::uint16_t port() const;
  /// Injects a fault on `joint` (thread-safe; takes effect within one plant step).
  void inject(ModbusSimFault fault, std::size_t joint, std::int32_t value = 0);
  /// Requests served and malformed/refused, for the process's exit summary.
  [[nodiscard]] std::uint64_t requests_served() const;
  [[nodiscard]] std::uint64_t requests_refused() const;
  /// True joint position [ju] of the plant (for tests and the status line).
  [[nodiscard]] double true_position(std::size_t joint) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sonoservo::host
