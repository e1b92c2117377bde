// The joint-bus interface the controller drives every cycle: a small set of calls that the
// simulated joints, CANopen CiA 402 and Modbus implementations all provide. init() runs at
// start-up (may block, may allocate); every other call is non-blocking and allocation-free.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace sonoservo::fw {

/// One joint's feedback [ju, ju/s, N·m or N].
struct JointFeedback {
  double position = 0.0;
  double velocity = 0.0;
  double effort = 0.0;
  bool fault = false;  ///< the drive reports a fault
  bool alive = true;   ///< the drive answered within its heartbeat time
};

/// One joint's command: a position drive uses position (+velocity feedforward), a torque
/// drive uses effort.
struct JointCommand {
  double position = 0.0;
  double velocity = 0.0;
  double effort = 0.0;
};

class JointBus {
 public:
  virtual ~JointBus() = default;
  /// Start-up: open the bus, configure the drives. False with `error` set on failure.
  virtual bool init(std::string& error) = 0;
  /// Request power-up (CiA 402: to operation enabled). Completion is reported by enabled().
  virtual void enable() = 0;
  /// Remove power (CiA 402: disable voltage / quick stop). Takes effect at once.
  virtual void disable() = 0;
  /// All drives are in operation enabled.
  [[nodiscard]] virtual bool enabled() const = 0;
  /// Feedback of the last cycle for the first out.size() joints.
  virtual void read(std::span<JointFeedback> out) = 0;
  /// Commands for this cycle (ignored while not enabled).
  virtual void write(std::span<const JointCommand> cmds) = 0;
  /// FaultCode bits the bus layer raises (drive fault, drive heartbeat, bus error) and the
  /// joint of the first one (0xFF: none).
  [[nodiscard]] virtual std::uint32_t fault_bits() const = 0;
  [[nodiscard]] virtual std::uint8_t fault_joint() const = 0;
  /// Simulated buses advance their plant by dt; real buses ignore it.
  virtual void advance(std::int64_t dt_ns) { (void)dt_ns; }
};

}  // namespace sonoservo::fw
