// Builds and owns the joint bus a board names (OS shell, start-up code): the in-process
// simulated joints, CANopen CiA 402 drives on a CAN adapter (SLCAN, SocketCAN, gs_usb, with an
// optional candump log), or Modbus drives. Everything here may block and allocate; the loop
// then only calls the JointBus, which does neither.
#pragma once

#include <memory>
#include <string>

#include "board/board.hpp"
#include "bus/joint_bus.hpp"

namespace sonoservo::can {
class CanTransport;
}
namespace sonoservo::canopen {
struct BusClock;
class CanopenBus;
}  // namespace sonoservo::canopen

namespace sonoservo::fw {

class SimBus;
class ModbusBus;

/// Command-line choices that override the board file's bus section.
struct BusOptions {
  std::string can_spec;  ///< "slcan:/dev/ttyACM0[@baud]", "socketcan:can0", "gs_usb[…]"; "" = board
  std::string can_log;  ///< candump -l format log of every CAN frame; "" = none
  std::string modbus;   ///< "HOST:PORT" (TCP) or a tty path (RTU); "" = the board's
  int io_priority = 0;  ///< SCHED_FIFO priority of a bus I/O thread (Modbus); 0 = SCHED_OTHER
};

class BusStack {
 public:
  BusStack();
  ~BusStack();
  BusStack(const BusStack&) = delete;
  BusStack& operator=(const BusStack&) = delete;

  /// Builds the bus of `board.bus` and runs its init() (CANopen: boot-up and SDO
  /// configuration of every drive). Simulated joints start at rest at `q0`. False with `error`
  /// naming the device, node or unit and the cause.
  bool build(const Board& board, const JointVector& q0, const BusOptions& opt, std::string& error);

  [[nodiscard]] JointBus& bus() { return *bus_; }
  [[nodiscard]] bool built() const { return bus_ != nullptr; }
  /// The simulated bus when the board runs on one, else null.
  [[nodiscard]] SimBus* sim() { return sim_; }
  /// One line for the start-up message: "simulated joints", "CANopen on slcan:/tmp/tty @ 1000
  /// kbit/s (3 drives)", "Modbus TCP 127.0.0.1:1502 (3 drives)".
  [[nodiscard]] const std::string& description() const { return description_; }
  /// What the bus's start-up found worth saying (one per line; CANopen: bus load, device
  /// type), empty when nothing.
  [[nodiscard]] const std::string& warnings() const { return warnings_; }
  /// The bus's I/O thread (Modbus) was given a SCHED_FIFO priority it could not get.
  [[nodiscard]] bool io_priority_refused() const;
  /// One line of the bus's counters for the exit summary ("" for simulated joints): CAN frames
  /// sent and received, dropped, malformed, error frames, bus-off; Modbus rounds, timeouts,
  /// exceptions, reconnections and round times. Not for the loop (allocates).
  [[nodiscard]] std::string summary() const;
  /// After the loop: power the drives off and leave them safe before the process exits.
  /// Disables, then runs `cycles` more bus cycles `period_ns` apart so the drives hear it
  /// (CANopen: "disable voltage" RPDOs and SYNC; Modbus: a round with enable low), then puts
  /// CANopen drives in NMT pre-operational (no PDOs: nothing moves them until the next start).
  void shutdown(std::int64_t period_ns, int cycles = 20);

 private:
  std::unique_ptr<canopen::BusClock> clock_;
  std::unique_ptr<can::CanTransport> transport_;
  std::unique_ptr<JointBus> bus_;
  SimBus* sim_ = nullptr;
  canopen::CanopenBus* canopen_ = nullptr;
  ModbusBus* modbus_ = nullptr;
  std::string description_;
  std::string warnings_;
};

}  // namespace sonoservo::fw
