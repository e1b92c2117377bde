// JointBus over CANopen CiA 402 drives behind a can::CanTransport (SocketCAN, SLCAN, gs_usb).
// init() (blocking, start-up only): NMT reset communication, wait for every drive's boot-up,
// SDO reads (1000h device type, 6076h rated torque) and the configuration writes of
// pdo_config.hpp, NMT start, wait for operational and the first TPDOs. The cycle: begin_cycle()
// drains the transport into the master and runs the watchdogs; end_cycle() sends one RPDO per
// drive, then SYNC. Both are bounded, non-blocking and allocation-free.
//
// disable() is "disable voltage" (controlword 0x00): the power stage is off at once, the motor
// coasts or its brake engages (drive configuration). quick_stop() is controlword 0x02: the drive
// decelerates on its quick-stop ramp (6085h, option code 605Ah) and then, with the usual option
// codes, goes to switch-on disabled; use it for a controlled stop of a moving axis when the
// controller cannot ramp it down itself.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "board/board.hpp"
#include "bus/joint_bus.hpp"
#include "can/can_transport.hpp"
#include "canopen/bus_clock.hpp"
#include "canopen/canopen_master.hpp"
#include "canopen/sdo_client.hpp"

namespace sonoservo::canopen {

/// Frames begin_cycle() takes from the transport per cycle at most (the rest wait).
inline constexpr std::size_t kMaxRxPerCycle = 64;
/// Wait between two transport.restart() attempts while bus-off or closed [ns].
inline constexpr std::int64_t kRestartInterval_ns = 100'000'000;

struct BusCounters {
  std::uint64_t tx_dropped = 0;        ///< RPDO or SYNC refused by the transport
  std::uint64_t restart_attempts = 0;  ///< transport.restart() calls
  std::uint64_t sdo_unexpected = 0;    ///< SDO responses with no transfer running (in the loop)
};

class CanopenBus final : public fw::JointBus {
 public:
  /// `board`, `transport` and `clock` must outlive the bus; the transport is opened by the
  /// caller before init(). `options`: bus-load settings (pdo_config.hpp), default every cycle.
  CanopenBus(const fw::Board& board, can::CanTransport& transport, BusClock& clock,
             const CanopenOptions& options = {});

  bool init(std::string& error) override;
  void enable() override { master_.enable(); }
  void disable() override { master_.disable(); }
  void reset_faults() override { master_.reset_faults(); }
  /// Controlword quick stop (see the header comment).
  void quick_stop() { master_.quick_stop(); }
  [[nodiscard]] bool enabled() const override { return master_.enabled(); }
  void read(std::span<fw::JointFeedback> out) override { master_.read(out); }
  void write(std::span<const fw::JointCommand> cmds) override { master_.write(cmds); }
  [[nodiscard]] std::uint32_t fault_bits() const override { return master_.fault_bits(); }
  [[nodiscard]] std::uint8_t fault_joint() const override { return master_.fault_joint(); }
  void begin_cycle(std::int64_t now_ns) override;
  void end_cycle(std::int64_t now_ns) override;
  [[nodiscard]] std::string_view fault_message() const override { return master_.fault_message(); }
  bool start_homing() override { return master_.start_homing(); }
  [[nodiscard]] int homing_state() const override { return master_.homing_state(); }
  /// Why homing failed ("homing failed: joint 1 'y' (node 2) reports a homing error …"), or
  /// "homing done"; fixed buffer, allocation-free.
  [[nodiscard]] std::string_view homing_message() const { return master_.homing_message(); }

  /// Sends NMT `cmd` to each of the board's nodes (not broadcast, so other devices on the bus
  /// are left alone); e.g. kStop or kPreOperational at shutdown, after disable(). Non-blocking;
  /// false when the transport refused a frame. After anything but kStart the watchdogs report
  /// the drives as not operational.
  bool send_nmt(NmtCommand cmd);
  /// Warnings from init() (cyclic bus load above 80 %, device type not 402, rated torque
  /// unreadable on a non-torque joint, optional objects refused), one per line; empty when none.
  [[nodiscard]] const std::string& warnings() const { return warnings_; }
  [[nodiscard]] const CanopenMaster& master() const { return master_; }
  [[nodiscard]] const BusCounters& counters() const { return counters_; }

 private:
  /// Takes in everything received (routing SDO responses to the clients).
  void drain(std::int64_t now_ns);
  /// Runs one SDO transfer to completion (blocking, start-up only): true when done.
  bool run_sdo(SdoClient& c);
  bool wait_for(std::int64_t timeout_ns, bool (CanopenBus::*ready)() const);
  [[nodiscard]] bool all_heard() const;
  [[nodiscard]] bool all_operational() const;
  [[nodiscard]] bool all_have_tpdo() const;
  bool configure(std::size_t joint, std::string& error);

  const fw::Board* board_;
  can::CanTransport* transport_;
  BusClock* clock_;
  CanopenMaster master_;
  std::array<SdoClient, fw::kMaxJoints> sdo_;
  std::array<can::CanFrame, kMaxRxPerCycle> rx_{};
  std::array<can::CanFrame, fw::kMaxJoints + 1> tx_{};
  CanopenOptions options_;
  std::uint32_t cycle_ = 0;  ///< end_cycle() calls, for the SYNC divider
  std::int64_t last_restart_ns_ = 0;
  BusCounters counters_;
  std::string warnings_;
};

}  // namespace sonoservo::canopen
