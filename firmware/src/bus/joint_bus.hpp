// The joint-bus interface the controller drives every cycle: a small set of calls that the
// simulated joints, CANopen CiA 402 and Modbus implementations all provide. init() runs at
// start-up (may block, may allocate); every other call is non-blocking and allocation-free.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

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
  /// The operator's fault reset while the drives stay off: clear latched bus faults (CiA 402:
  /// EMCY latches; fault-reset edges to drives in fault). Bits clear once the drives answer.
  virtual void reset_faults() {}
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
  /// Start of a control cycle at `now_ns`, before read(): a real bus takes in what arrived
  /// since the last cycle (feedback, heartbeats, emergencies) and runs its watchdogs.
  virtual void begin_cycle(std::int64_t now_ns) { (void)now_ns; }
  /// End of a control cycle, after write(): a real bus sends this cycle's setpoints (CANopen:
  /// the RPDOs, then SYNC).
  virtual void end_cycle(std::int64_t now_ns) { (void)now_ns; }
  /// Simulated buses advance their plant by dt; real buses ignore it.
  virtual void advance(std::int64_t dt_ns) { (void)dt_ns; }
  /// One sentence on the first active bus fault ("joint 2 (node 3): heartbeat lost: no
  /// heartbeat for 21 ms"), empty when none. Written by the RT side into a fixed buffer; the
  /// view stays valid until the next cycle.
  [[nodiscard]] virtual std::string_view fault_message() const { return {}; }
  /// Homing through the drives (CiA 402 homing mode): start it; false when the bus has no
  /// homing of its own (the controller then moves to the board's home pose).
  virtual bool start_homing() { return false; }
  /// Homing progress: 0 idle, 1 running, 2 done, −1 failed.
  [[nodiscard]] virtual int homing_state() const { return 0; }
};

}  // namespace sonoservo::fw
