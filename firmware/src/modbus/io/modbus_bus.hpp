// JointBus over Modbus TCP or RTU drives (docs/buses.md; register map in
// modbus/drive_register_map.hpp). A Modbus round trip does not fit a 1 ms cycle reliably, so
// the I/O runs on a worker thread of its own: each round it writes every joint's
// command block and reads its status block, at most once every rate_divider · period, and
// publishes the feedback through a lock-free latest-value handoff. The controller's calls
// (begin_cycle, read, write, end_cycle, enable, disable, fault_*) only copy snapshots: no lock,
// no system call, no allocation.
//
// Timing: a round is 2 transactions per joint; rounds start every rate_divider · period, or at
// once when the last one overran. Feedback is as old as the round that read it (≤ one round
// time + the time between rounds + one control cycle); commands reach a drive within
// rate_divider · period + one round time after the end_cycle that published them. A joint
// whose feedback is older than watchdogs.drive_heartbeat_ns (measured on the controller's
// clock, from the cycle that first saw it) is reported alive = false with kDriveHeartbeat.
// Choose drive_heartbeat_ns > modbus.timeout_ns + round time + rate_divider · period.
//
// Faults: a timeout, an exception or a lost connection raises kBusError with a sentence naming
// the endpoint, unit and registers ("modbus 127.0.0.1:1502 unit 2: read of registers 16..22
// timed out after 20 ms") until a round in which every joint answered; fault_joint() is the
// joint of that transaction (0 for the connection itself). A drive's fault bit raises
// kDriveFault with its fault code; enable() after it sends one fault-reset edge. Reconnection:
// after a lost connection, or 3 rounds in which no drive answered at all, the worker closes
// the connection and tries again every modbus.reconnect_ns by itself. No drive homing
// (start_homing() returns false). The worker inherits the creating thread's CPU affinity.
//
// Scheduling: the worker is SCHED_OTHER unless given an I/O priority, then SCHED_FIFO at it
// (sonoservo-ctl: one below the loop's --rt-priority). It sleeps in poll() between requests,
// so a real-time worker costs the loop nothing, but it keeps the feedback fresh when the rest
// of the machine is busy: a SCHED_OTHER worker on a loaded computer can miss the drive
// heartbeat (seen: 36 ms without a round, heartbeat 20 ms).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "board/board.hpp"
#include "bus/fixed_text.hpp"
#include "bus/joint_bus.hpp"
#include "modbus/drive_register_map.hpp"
#include "modbus/latest_value.hpp"

namespace sonoservo::fw {

namespace modbus {

class ModbusLink;

/// What the worker publishes after each round (or connection attempt).
struct FeedbackSnapshot {
  struct Joint {
    DriveStatus status;       ///< last good status block
    std::uint32_t fresh = 0;  ///< good status reads so far
    bool link_error = false;  ///< this joint's last transaction failed
  };
  std::array<Joint, kMaxJoints> joint{};
  std::uint64_t round = 0;
  bool connected = false;
  std::uint8_t error_joint = 0xFF;  ///< joint of `error` (0xFF: the connection itself)
  FixedText<160> error;             ///< current bus error, empty when none
};

/// What the controller publishes for the worker.
struct CommandSnapshot {
  struct Joint {
    std::int32_t position_counts = 0;
    std::int32_t velocity_counts_s = 0;
    std::int16_t torque_permille = 0;
  };
  std::array<Joint, kMaxJoints> joint{};
  bool enable = false;
  bool valid = false;              ///< targets written since enable() (else: hold)
  std::uint32_t enable_count = 0;  ///< enable() calls (a new one resets faulted drives)
};

/// Counters of the I/O worker (readable from any thread).
struct ModbusCounters {
  std::uint64_t rounds = 0;  ///< complete rounds (every joint answered)
  std::uint64_t timeouts = 0;
  std::uint64_t exceptions = 0;
  std::uint64_t protocol_errors = 0;  ///< malformed answers
  std::uint64_t disconnects = 0;
  std::uint64_t reconnects = 0;  ///< successful reconnections
  std::uint64_t reconnect_attempts = 0;
  std::int64_t round_p50_ns = 0;  ///< median of the last 1024 complete rounds
  std::int64_t round_max_ns = 0;  ///< longest complete round
};

}  // namespace modbus

class ModbusBus final : public JointBus {
 public:
  /// Drives of `board` (bus: modbus): joint i is unit board.joints[i].bus_node_id.
  /// `io_priority`: SCHED_FIFO priority of the I/O worker (1..99), 0 = SCHED_OTHER.
  explicit ModbusBus(const Board& board, int io_priority = 0);
  ~ModbusBus() override;
  ModbusBus(const ModbusBus&) = delete;
  ModbusBus& operator=(const ModbusBus&) = delete;

  /// Connects, reads every drive's status once, writes each a disabled command block holding
  /// its position, then starts the I/O worker. False with `error` naming the unit and cause.
  bool init(std::string& error) override;
  void enable() override;
  void disable() override;
  void reset_faults() override;
  [[nodiscard]] bool enabled() const override;
  void read(std::span<JointFeedback> out) override;
  void write(std::span<const JointCommand> cmds) override;
  [[nodiscard]] std::uint32_t fault_bits() const override { return fault_bits_; }
  [[nodiscard]] std::uint8_t fault_joint() const override { return fault_joint_; }
  void begin_cycle(std::int64_t now_ns) override;
  void end_cycle(std::int64_t now_ns) override;
  [[nodiscard]] std::string_view fault_message() const override { return message_.view(); }

  /// Stops the worker and closes the connection (idempotent; the destructor calls it).
  void stop();
  /// Worker counters (any thread).
  [[nodiscard]] modbus::ModbusCounters counters() const;
  /// What init() could not set up but runs without (the worker's priority), "" when none.
  [[nodiscard]] const std::string& warning() const { return warning_; }
  /// init() could not give the worker its SCHED_FIFO priority.
  [[nodiscard]] bool io_priority_refused() const { return io_refused_; }
  /// Age of joint i's feedback at the last begin_cycle [ns].
  [[nodiscard]] std::int64_t feedback_age_ns(std::size_t i) const;
  /// Raw status block of joint i as of the last begin_cycle (diagnostics, tests).
  [[nodiscard]] modbus::DriveStatus drive_status(std::size_t i) const;

 private:
  struct Worker;
  void worker_main(modbus::FeedbackSnapshot fb);
  void worker_round(modbus::FeedbackSnapshot& fb, const modbus::CommandSnapshot& cmd);
  [[nodiscard]] modbus::CommandRegisters build_command(std::size_t i,
                                                       const modbus::FeedbackSnapshot& fb,
                                                       const modbus::CommandSnapshot& cmd);
  void update_faults(std::int64_t now_ns);

  Board board_;
  int io_priority_;
  bool io_refused_ = false;
  std::string warning_;
  std::size_t n_;
  std::int64_t round_period_ns_;

  // Controller (RT) side.
  modbus::FeedbackSnapshot fb_{};
  modbus::CommandSnapshot cmd_{};
  std::array<std::uint32_t, kMaxJoints> seen_fresh_{};
  std::array<std::int64_t, kMaxJoints> fresh_ns_{};
  std::array<std::int64_t, kMaxJoints> age_ns_{};
  std::array<bool, kMaxJoints> alive_{};
  bool first_cycle_ = true;
  std::uint64_t enable_round_ = 0;  ///< enabled() needs a status from a later round
  std::uint32_t fault_bits_ = 0;
  std::uint8_t fault_joint_ = 0xFF;
  FixedText<200> message_;

  // Handoffs.
  modbus::LatestValue<modbus::FeedbackSnapshot> feedback_;
  modbus::LatestValue<modbus::CommandSnapshot> commands_;

  // Worker side (link, counters, per-joint enable state).
  std::unique_ptr<Worker> w_;
  std::atomic<bool> running_{false};
  std::thread worker_;
};

}  // namespace sonoservo::fw
