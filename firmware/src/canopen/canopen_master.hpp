// The cyclic part of the CANopen master: per-drive feedback from the TPDOs, heartbeat and EMCY
// consumers, the CiA 402 power sequence, setpoints as RPDOs, drive homing, watchdogs and the
// fault message. Holds no transport: frames go in through on_frame() and out through
// build_cycle_frames(). Everything here is bounded, non-blocking and allocation-free.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "board/board.hpp"
#include "bus/fixed_text.hpp"
#include "bus/joint_bus.hpp"
#include "can/can_transport.hpp"
#include "canopen/cia301.hpp"
#include "canopen/cia402.hpp"
#include "canopen/pdo_config.hpp"
#include "sonoservo/protocol/types.hpp"

namespace sonoservo::canopen {

/// What on_frame() made of a frame.
enum class FrameKind : std::uint8_t {
  kHandled,    ///< TPDO, heartbeat or EMCY of one of our drives
  kSdo,        ///< an SDO response (0x580 + node) of one of our drives: for its SdoClient
  kUnknown,    ///< not ours (other nodes, our own SYNC/NMT echo, RTR, extended): ignored
  kMalformed,  ///< ours but of the wrong length: dropped
  kError,      ///< an error frame from the adapter
};

struct MasterCounters {
  std::uint64_t frames_handled = 0;
  std::uint64_t unknown_ignored = 0;
  std::uint64_t malformed = 0;
  std::uint64_t error_frames = 0;
  std::uint64_t emcy_received = 0;
};

/// Per-drive state, for tests and diagnostics.
struct DriveView {
  std::uint8_t node = 0;
  std::uint8_t nmt_state = 0xFF;  ///< last heartbeat state; 0xFF: never heard
  std::uint16_t statusword = 0;
  std::uint16_t controlword = 0;  ///< sent last cycle
  std::int8_t mode_display = 0;   ///< 6061h
  std::int8_t mode_command = 0;   ///< 6060h in the RPDO
  std::int32_t position_counts = 0;
  std::int32_t velocity_counts_s = 0;
  std::int16_t torque_permille = 0;
  std::int32_t target = 0;  ///< last RPDO target [counts, counts/s or ‰]
  bool has_tpdo1 = false;
  bool has_tpdo2 = false;
  bool emcy_latched = false;
  Emcy emcy;
};

class CanopenMaster {
 public:
  explicit CanopenMaster(const fw::Board& board, const CanopenOptions& options = {});

  /// Rated motor torque 6076h [mN·m], read at start-up (scales 6071h / 6077h).
  void set_rated_torque(std::size_t joint, std::uint32_t rated_mnm);
  /// Takes in one received frame at `now_ns`.
  FrameKind on_frame(const can::CanFrame& f, std::int64_t now_ns);
  /// Forgets every heartbeat heard so far (before NMT reset communication).
  void forget_heartbeats();
  /// The drives were started (NMT start sent): from now on heartbeats, NMT states and TPDOs
  /// are watched.
  void start_watching(std::int64_t now_ns);
  /// Watchdogs and fault bits at `now_ns`; `bus` and `transport_name` describe the adapter.
  void check(std::int64_t now_ns, can::BusState bus, std::string_view transport_name);

  /// CiA 402 power requests (take effect in the next build_cycle_frames()). enable() is also
  /// the fault reset: it clears the EMCY latches and lets a drive in fault get fault resets
  /// (rising edges of controlword bit 7) until it reaches operation enabled; a drive that faults
  /// later is not reset again without another enable().
  void enable();
  void disable();
  /// The operator's fault reset while the drives stay off: clears the EMCY latches and sends
  /// fault-reset edges (controlword bit 7) to drives in fault, which return to switch-on
  /// disabled; the fault bits clear as their statuswords come back.
  void reset_faults();
  void quick_stop();
  [[nodiscard]] bool enabled() const;

  void read(std::span<fw::JointFeedback> out) const;
  void write(std::span<const fw::JointCommand> cmds);
  /// This cycle's RPDOs (one per drive) followed by the SYNC; returns the frames written.
  std::size_t build_cycle_frames(std::span<can::CanFrame> out);

  /// Drive homing (canopen.homing == kDrive); false when the board has none.
  bool start_homing();
  /// 0 idle, 1 running, 2 done, −1 failed (homing_message() says why).
  [[nodiscard]] int homing_state() const;
  [[nodiscard]] std::string_view homing_message() const { return homing_message_.view(); }

  [[nodiscard]] std::uint32_t fault_bits() const { return fault_bits_; }
  [[nodiscard]] std::uint8_t fault_joint() const { return fault_joint_; }
  [[nodiscard]] std::string_view fault_message() const { return fault_message_.view(); }

  [[nodiscard]] const MasterCounters& counters() const { return counters_; }
  [[nodiscard]] std::size_t size() const { return n_; }
  [[nodiscard]] const DriveView& drive(std::size_t joint) const { return drives_[joint].v; }
  /// Joint index of node `node`, or size() when it is not one of ours.
  [[nodiscard]] std::size_t joint_of_node(std::uint8_t node) const;
  /// Heard a boot-up or heartbeat from the drive since construction.
  [[nodiscard]] bool heard(std::size_t joint) const { return drives_[joint].v.nmt_state != 0xFF; }

 private:
  enum class HomingPhase : std::uint8_t { kIdle, kSwitching, kRunning, kDone, kFailed };
  struct Drive {
    DriveView v;
    fw::DriveMode mode = fw::DriveMode::kPosition;
    OpMode cyclic_mode = OpMode::kCyclicPosition;
    double counts_per_ju = 1.0;      ///< [counts/ju]
    double effort_per_permille = 0;  ///< joint effort of 1 ‰ [N·m or N]
    double kp = 0.0;                 ///< velocity drives [1/s]
    std::int64_t last_heartbeat_ns = 0;
    std::int64_t last_tpdo1_ns = 0;
    std::int64_t last_tpdo2_ns = 0;
    bool commanded = false;  ///< write() gave a target since operation enabled
    /// enable() was called since the drive was last in operation enabled: only then is a fault
    /// reset sent (a drive that faults while running stays in fault until the next enable()).
    bool reset_allowed = false;
    std::int32_t command = 0;
    bool homing_started_edge = false;
    bool homing_seen_clear = false;
    int homing_cycles = 0;
    bool homed = false;
  };
  void on_tpdo1(Drive& d, const can::CanFrame& f, std::int64_t now_ns);
  void on_tpdo2(Drive& d, const can::CanFrame& f, std::int64_t now_ns);
  void on_heartbeat(Drive& d, std::uint8_t state, std::int64_t now_ns);
  void step_homing();
  void finish_homing(HomingPhase phase);
  /// Starts the fault message with "joint 1 'y' (node 2): ".
  void begin_message(std::size_t joint);
  void raise(std::size_t joint, protocol::FaultCode code);

  const fw::Board* board_;
  std::size_t n_;
  std::array<Drive, fw::kMaxJoints> drives_{};
  DriveTarget target_ = DriveTarget::kDisabled;
  bool watching_ = false;
  std::int64_t tpdo1_limit_ns_ = 0;  ///< TPDO watchdogs: heartbeat limit, or 2 intervals if longer
  std::int64_t tpdo2_limit_ns_ = 0;
  std::int64_t now_ns_ = 0;
  std::int64_t enable_started_ns_ = 0;
  bool reached_enabled_ = false;  ///< all drives were enabled since the last enable attempt

  HomingPhase homing_ = HomingPhase::kIdle;
  std::int64_t homing_started_ns_ = 0;
  fw::FixedText<160> homing_message_;

  std::uint32_t fault_bits_ = 0;
  std::uint8_t fault_joint_ = 0xFF;
  fw::FixedText<192> fault_message_;
  MasterCounters counters_;
};

}  // namespace sonoservo::canopen
