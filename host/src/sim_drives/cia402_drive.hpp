// One simulated CANopen CiA 402 drive: NMT slave (boot-up, pre-operational, operational,
// stopped), heartbeat producer (1017h), EMCY producer, SDO server, generic PDO mapping (RPDOs
// applied on SYNC, TPDOs sent on SYNC from whatever 1600h…/1A00h… hold), the CiA 402 power
// state machine and the modes csp (8), csv (9), cst (10) and homing (6), moving one joint of a
// SimJoints plant. Pure logic: frames in, frames out, time [ns] passed as an argument.
//
// Units on the bus: position [counts] (motor encoder counts, joint value × gear_ratio ×
// counts_per_rev / 2π), velocity [counts/s], torque [‰ of 6076h, the motor rated torque in
// mN·m]. Motor torque = joint effort / gear_ratio (revolute) or / (1000 · gear_ratio) for a
// prismatic joint (gear_ratio in rad/mm, effort in N).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "board/board.hpp"
#include "can/can_frame.hpp"
#include "canopen/cob_id.hpp"
#include "sim/sim_joints.hpp"
#include "sim_drives/cia402_state.hpp"
#include "sim_drives/object_dictionary.hpp"
#include "sim_drives/sdo_server.hpp"

namespace sonoservo::host::sim_drives {

/// Device type 1000h: CiA 402 drive, servo (0x0002'0192).
inline constexpr std::uint32_t kDeviceTypeServo = 0x0002'0192;

/// Modes of operation (6060h / 6061h).
namespace op_mode {
inline constexpr std::int8_t kHoming = 6;
inline constexpr std::int8_t kCsp = 8;
inline constexpr std::int8_t kCsv = 9;
inline constexpr std::int8_t kCst = 10;
}  // namespace op_mode

/// Fixed-capacity list of frames a drive or the network produced.
class FrameList {
 public:
  static constexpr std::size_t kCapacity = 256;
  /// False (and counted) when full.
  bool push(const can::CanFrame& f);
  void clear() { size_ = 0; }
  [[nodiscard]] std::span<const can::CanFrame> frames() const { return {buf_.data(), size_}; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_; }

 private:
  std::array<can::CanFrame, kCapacity> buf_{};
  std::size_t size_ = 0;
  std::uint64_t dropped_ = 0;
};

struct DriveConfig {
  std::uint8_t node_id = 1;
  std::size_t joint = 0;  ///< plant joint index
  fw::JointType type = fw::JointType::kRevolute;
  double gear_ratio = 1.0;                    ///< motor rad per ju
  std::uint32_t counts_per_rev = 4096;        ///< motor encoder
  bool torque_plant = false;                  ///< plant takes effort (cst) instead of a setpoint
  std::uint32_t rated_torque_mnm = 1000;      ///< 6076h [mN·m]
  double following_error_max = 0.1;           ///< [ju]: statusword bit 13 in csp above this
  std::int64_t homing_delay_ns = 50'000'000;  ///< methods 35/37: time until home is set
  std::int64_t homing_move_ns = 200'000'000;  ///< other methods: length of the search move
};

/// The drive of board joint `i` (node id, gear, encoder, rated torque from the sim's effort_max).
DriveConfig drive_config_from_board(const fw::Board& board, std::size_t i);

/// Counts per joint unit.
[[nodiscard]] double counts_per_ju(const DriveConfig& c);
/// Motor torque [N·m] per joint effort [N·m or N].
[[nodiscard]] double motor_torque_per_effort(const DriveConfig& c);

struct DriveCounters {
  std::uint64_t frames_in = 0;   ///< frames addressed to this drive (incl. NMT, SYNC)
  std::uint64_t frames_out = 0;  ///< frames it sent
  std::uint64_t emcy_sent = 0;
  std::uint64_t rpdo_applied = 0;
  std::uint64_t tpdo_sent = 0;
  std::uint64_t heartbeats = 0;
  std::uint64_t boot_ups = 0;
};

class Cia402Drive final : public SdoWriteHook {
 public:
  Cia402Drive() = default;
  explicit Cia402Drive(const DriveConfig& cfg);

  /// Power-on: initialises the dictionary, sends the boot-up message, enters pre-operational.
  void power_on(std::int64_t now_ns, fw::SimJoints& plant, FrameList& out);
  /// One frame seen on the bus (NMT, SYNC, SDO, RPDO; other frames are ignored).
  void receive(const can::CanFrame& f, std::int64_t now_ns, fw::SimJoints& plant, FrameList& out);
  /// Before each plant step: heartbeat, homing, csv integration, plant command; `dt_ns` is the
  /// step about to be taken.
  void step(std::int64_t now_ns, std::int64_t dt_ns, fw::SimJoints& plant, FrameList& out);

  // Fault injection.
  void set_heartbeat_stopped(bool stopped) { heartbeat_stopped_ = stopped; }
  /// Silent: the drive keeps working but sends nothing at all.
  void set_silent(bool silent) { silent_ = silent; }
  /// Sends one EMCY with `code` (not in Stopped); the state does not change.
  void raise_emcy(std::uint16_t code, FrameList& out);
  /// Trips the drive: fault state, 603Fh = code, EMCY; cleared by a fault reset.
  void trip(std::uint16_t code, fw::SimJoints& plant, FrameList& out);

  [[nodiscard]] canopen::NmtState nmt() const { return nmt_; }
  [[nodiscard]] Cia402State state() const { return state_; }
  [[nodiscard]] std::uint16_t statusword() const;
  [[nodiscard]] std::int8_t mode_display() const { return mode_display_; }
  [[nodiscard]] bool homing_attained() const { return homing_ == Homing::kDone; }
  [[nodiscard]] bool heartbeat_stopped() const { return heartbeat_stopped_; }
  [[nodiscard]] bool silent() const { return silent_; }
  [[nodiscard]] const DriveConfig& config() const { return cfg_; }
  [[nodiscard]] const ObjectDictionary& dictionary() const { return od_; }
  [[nodiscard]] ObjectDictionary& dictionary() { return od_; }
  [[nodiscard]] const DriveCounters& counters() const { return counters_; }
  [[nodiscard]] const SdoCounters& sdo_counters() const { return sdo_.counters(); }

  // SdoWriteHook.
  std::uint32_t check_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value) override;
  void written(std::uint16_t index, std::uint8_t sub) override;

 private:
  enum class Homing : std::uint8_t { kIdle, kRunning, kDone, kError };

  void build_dictionary(ObjectDictionary& od) const;
  void reset(bool communication_only, std::int64_t now_ns, fw::SimJoints& plant, FrameList& out);
  void send(const can::CanFrame& f, FrameList& out);
  void on_nmt(const can::CanFrame& f, std::int64_t now_ns, fw::SimJoints& plant, FrameList& out);
  void on_sync(std::int64_t now_ns, fw::SimJoints& plant, FrameList& out);
  void apply_rpdo(std::size_t n, FrameList& out);
  void send_tpdo(std::size_t n, FrameList& out);
  void process_dirty(std::int64_t now_ns, FrameList& out);
  void on_controlword(std::int64_t now_ns, FrameList& out);
  void on_mode();
  void on_target(std::int64_t now_ns);
  void enter(Cia402State s, std::int64_t now_ns);
  void send_emcy(std::uint16_t code, std::uint8_t error_register, FrameList& out);
  void update_actuals(const fw::SimJoints& plant);
  void command_plant(std::int64_t now_ns, std::int64_t dt_ns, fw::SimJoints& plant);
  [[nodiscard]] bool mode_supported(std::int8_t mode) const;
  [[nodiscard]] double q_of_counts(std::int32_t counts) const;
  [[nodiscard]] std::int64_t interpolation_period_ns() const;

  DriveConfig cfg_;
  ObjectDictionary od_;
  SdoServer sdo_;
  canopen::NmtState nmt_ = canopen::NmtState::kBootUp;
  Cia402State state_ = Cia402State::kNotReadyToSwitchOn;
  std::int8_t mode_display_ = 0;
  std::uint16_t last_controlword_ = 0;
  std::uint8_t dirty_ = 0;  ///< objects written since the last process_dirty (kDirty* bits)

  // RPDOs received since the last SYNC (applied on SYNC).
  std::array<can::CanFrame, kPdoCount> rpdo_buf_{};
  std::array<bool, kPdoCount> rpdo_pending_{};
  std::array<std::uint32_t, kPdoCount> tpdo_sync_count_{};

  // Motion state [ju].
  double home_offset_ju_ = 0.0;  ///< raw position that reads as 0 counts (after homing)
  double q_cmd_ = 0.0;           ///< setpoint given to the plant
  double seg_start_ = 0.0;       ///< csp: interpolation from this setpoint …
  double seg_end_ = 0.0;         ///< … to the last target, over one interpolation period
  std::int64_t seg_t0_ns_ = 0;
  Homing homing_ = Homing::kIdle;
  std::int64_t homing_t0_ns_ = 0;
  double q_meas_ = 0.0;

  std::int64_t next_heartbeat_ns_ = 0;
  bool heartbeat_stopped_ = false;
  bool silent_ = false;
  DriveCounters counters_;
};

}  // namespace sonoservo::host::sim_drives
