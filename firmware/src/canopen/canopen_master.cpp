#include "canopen/canopen_master.hpp"

#include <cmath>
#include <limits>

#include "canopen/cob_id.hpp"
#include "canopen/pdo_config.hpp"
#include "sonoservo/protocol/types.hpp"

namespace sonoservo::canopen {
namespace {

constexpr double kTwoPi = 6.283185307179586;

template <typename T>
T saturate(double v) {
  if (!std::isfinite(v)) return 0;
  constexpr auto lo = static_cast<double>(std::numeric_limits<T>::min());
  constexpr auto hi = static_cast<double>(std::numeric_limits<T>::max());
  if (v <= lo) return std::numeric_limits<T>::min();
  if (v >= hi) return std::numeric_limits<T>::max();
  return static_cast<T>(std::lround(v));
}

std::int32_t le_i32(const std::array<std::uint8_t, 8>& d, std::size_t at) {
  const std::uint32_t u =
      static_cast<std::uint32_t>(d[at]) | (static_cast<std::uint32_t>(d[at + 1]) << 8) |
      (static_cast<std::uint32_t>(d[at + 2]) << 16) | (static_cast<std::uint32_t>(d[at + 3]) << 24);
  return static_cast<std::int32_t>(u);
}
std::uint16_t le_u16(const std::array<std::uint8_t, 8>& d, std::size_t at) {
  return static_cast<std::uint16_t>(d[at] | (d[at + 1] << 8));
}

constexpr std::uint32_t bit(protocol::FaultCode c) {
  return 1U << static_cast<unsigned>(c);
}

}  // namespace

CanopenMaster::CanopenMaster(const fw::Board& board, const CanopenOptions& options)
    : board_(&board), n_(board.n_joints) {
  const std::int64_t hb = board.watchdogs.drive_heartbeat_ns;
  const std::int64_t sync_ns = board.period_ns * clamp_every(options.sync_divider);
  const std::int64_t tpdo2_ns = sync_ns * clamp_every(options.tpdo2_every);
  tpdo1_limit_ns_ = 2 * sync_ns > hb ? 2 * sync_ns : hb;
  tpdo2_limit_ns_ = 2 * tpdo2_ns > hb ? 2 * tpdo2_ns : hb;
  if (n_ > fw::kMaxJoints) n_ = fw::kMaxJoints;
  for (std::size_t i = 0; i < n_; ++i) {
    const fw::JointConfig& j = board.joints[i];
    Drive& d = drives_[i];
    d.v.node = j.bus_node_id;
    d.mode = j.drive_mode;
    d.cyclic_mode = op_mode_of(j.drive_mode);
    d.v.mode_command = static_cast<std::int8_t>(d.cyclic_mode);
    d.counts_per_ju = static_cast<double>(j.encoder_counts_per_rev) * j.gear_ratio / kTwoPi;
    d.kp = j.gains.kp;
  }
}

void CanopenMaster::set_rated_torque(std::size_t joint, std::uint32_t rated_mnm) {
  if (joint >= n_) return;
  const fw::JointConfig& j = board_->joints[joint];
  // 1 ‰ of the rated motor torque [N·m], through the gear to the joint.
  const double motor_nm = static_cast<double>(rated_mnm) / 1000.0 / 1000.0;
  const double to_joint =
      j.type == fw::JointType::kPrismatic ? j.gear_ratio * 1000.0 : j.gear_ratio;
  drives_[joint].effort_per_permille = motor_nm * to_joint;
}

std::size_t CanopenMaster::joint_of_node(std::uint8_t node) const {
  for (std::size_t i = 0; i < n_; ++i) {
    if (drives_[i].v.node == node) return i;
  }
  return n_;
}

FrameKind CanopenMaster::on_frame(const can::CanFrame& f, std::int64_t now_ns) {
  if (f.error) {
    ++counters_.error_frames;
    return FrameKind::kError;
  }
  if (f.extended || f.rtr || f.id > can::kMaxStandardId) {
    ++counters_.unknown_ignored;
    return FrameKind::kUnknown;
  }
  const std::size_t joint = joint_of_node(node_of(f.id));
  if (joint >= n_ || node_of(f.id) == 0) {
    ++counters_.unknown_ignored;
    return FrameKind::kUnknown;
  }
  Drive& d = drives_[joint];
  const std::uint32_t fc = function_code(f.id);
  bool ok = false;
  switch (fc) {
    case kTpdo1Base:
      ok = f.len == kTpdo1Length;
      if (ok) on_tpdo1(d, f, now_ns);
      break;
    case kTpdo2Base:
      ok = f.len == kTpdo2Length;
      if (ok) on_tpdo2(d, f, now_ns);
      break;
    case kEmcyBase:
      if (const auto e = decode_emcy(f)) {
        ok = true;
        ++counters_.emcy_received;
        // 0x0000 (error reset) neither raises nor clears the latch: enable() does.
        if (e->error_code != 0 && !d.v.emcy_latched) {
          d.v.emcy = *e;
          d.v.emcy_latched = true;
        }
      }
      break;
    case kHeartbeatBase:
      if (const auto s = decode_heartbeat(f)) {
        ok = true;
        on_heartbeat(d, *s, now_ns);
      }
      break;
    case kSdoTxBase:
      if (f.len != 8) break;
      ++counters_.frames_handled;
      return FrameKind::kSdo;
    default:
      ++counters_.unknown_ignored;
      return FrameKind::kUnknown;
  }
  if (!ok) {
    ++counters_.malformed;
    return FrameKind::kMalformed;
  }
  ++counters_.frames_handled;
  return FrameKind::kHandled;
}

void CanopenMaster::on_tpdo1(Drive& d, const can::CanFrame& f, std::int64_t now_ns) {
  d.v.statusword = le_u16(f.data, 0);
  d.v.position_counts = le_i32(f.data, 2);
  d.v.mode_display = static_cast<std::int8_t>(f.data[6]);
  d.v.has_tpdo1 = true;
  d.last_tpdo1_ns = now_ns;
}

void CanopenMaster::on_tpdo2(Drive& d, const can::CanFrame& f, std::int64_t now_ns) {
  d.v.velocity_counts_s = le_i32(f.data, 0);
  d.v.torque_permille = static_cast<std::int16_t>(le_u16(f.data, 4));
  d.v.has_tpdo2 = true;
  d.last_tpdo2_ns = now_ns;
}

void CanopenMaster::on_heartbeat(Drive& d, std::uint8_t state, std::int64_t now_ns) {
  d.v.nmt_state = state;
  d.last_heartbeat_ns = now_ns;
}

void CanopenMaster::forget_heartbeats() {
  for (std::size_t i = 0; i < n_; ++i) drives_[i].v.nmt_state = 0xFF;
}

void CanopenMaster::start_watching(std::int64_t now_ns) {
  watching_ = true;
  now_ns_ = now_ns;
  for (std::size_t i = 0; i < n_; ++i) {
    Drive& d = drives_[i];
    d.last_heartbeat_ns = now_ns;
    if (!d.v.has_tpdo1) d.last_tpdo1_ns = now_ns;
    if (!d.v.has_tpdo2) d.last_tpdo2_ns = now_ns;
  }
}

void CanopenMaster::begin_message(std::size_t joint) {
  fault_message_.clear();
  fault_message_.add("joint ").udec(joint).add(" '").add(board_->joints[joint].name.view());
  fault_message_.add("' (node ").udec(drives_[joint].v.node).add("): ");
}

void CanopenMaster::raise(std::size_t joint, protocol::FaultCode code) {
  fault_bits_ |= bit(code);
  if (fault_joint_ == 0xFF) fault_joint_ = static_cast<std::uint8_t>(joint);
}

void CanopenMaster::check(std::int64_t now_ns, can::BusState bus, std::string_view transport_name) {
  now_ns_ = now_ns;
  fault_bits_ = 0;
  fault_joint_ = 0xFF;
  fault_message_.clear();
  bool have_message = false;
  if (bus == can::BusState::kBusOff || bus == can::BusState::kClosed) {
    fault_bits_ |= bit(protocol::FaultCode::kBusError);
    fault_message_.add(transport_name).add(": ");
    fault_message_.add(bus == can::BusState::kBusOff ? "CAN controller is bus-off"
                                                     : "adapter closed or lost");
    fault_message_.add(", restarting");
    have_message = true;  // bus-wide: fault_joint stays 0xFF
  }
  const std::int64_t hb_limit = board_->watchdogs.drive_heartbeat_ns;
  for (std::size_t i = 0; i < n_; ++i) {
    Drive& d = drives_[i];
    if (watching_) {
      const std::int64_t hb_age = now_ns - d.last_heartbeat_ns;
      const std::int64_t tpdo1_age = now_ns - d.last_tpdo1_ns;
      const std::int64_t tpdo2_age = now_ns - d.last_tpdo2_ns;
      const bool tpdo_late = tpdo1_age > tpdo1_limit_ns_ || tpdo2_age > tpdo2_limit_ns_;
      const std::int64_t pdo_age = tpdo1_age > tpdo1_limit_ns_ ? tpdo1_age : tpdo2_age;
      const bool not_operational =
          d.v.nmt_state != static_cast<std::uint8_t>(NmtState::kOperational);
      if (hb_age > hb_limit || tpdo_late || not_operational) {
        raise(i, protocol::FaultCode::kDriveHeartbeat);
        if (!have_message) {
          begin_message(i);
          if (hb_age > hb_limit) {
            fault_message_.add("no heartbeat for ").dec(hb_age / 1'000'000).add(" ms");
          } else if (not_operational) {
            fault_message_.add("NMT state ").add(nmt_state_name(d.v.nmt_state));
            fault_message_.add(" (expected operational)");
          } else {
            fault_message_.add("no TPDO for ").dec(pdo_age / 1'000'000).add(" ms");
          }
          have_message = true;
        }
      }
    }
    const DriveState st = decode_statusword(d.v.statusword);
    const bool drive_fault =
        d.v.has_tpdo1 && (st == DriveState::kFault || st == DriveState::kFaultReactionActive);
    if (drive_fault) {
      raise(i, protocol::FaultCode::kDriveFault);
      if (!have_message) {
        begin_message(i);
        fault_message_.add("drive in ").add(drive_state_name(st));
        have_message = true;
      }
    }
    if (d.v.emcy_latched) {
      raise(i, protocol::FaultCode::kDriveEmergency);
      if (!have_message) {
        begin_message(i);
        fault_message_.add("EMCY ").hex(d.v.emcy.error_code, 4).add(' ');
        fault_message_.add(emcy_description(d.v.emcy.error_code));
        fault_message_.add(", error register ").hex(d.v.emcy.error_register, 2).add(" (");
        fault_message_.add(error_register_name(d.v.emcy.error_register)).add("), data");
        for (const std::uint8_t b : d.v.emcy.manufacturer) fault_message_.add(' ').hex_digits(b, 2);
        have_message = true;
      }
    }
    if (target_ == DriveTarget::kOperationEnabled && st != DriveState::kOperationEnabled &&
        !drive_fault && now_ns - enable_started_ns_ > board_->canopen.enable_timeout_ns) {
      raise(i, protocol::FaultCode::kDriveFault);
      if (!have_message) {
        begin_message(i);
        fault_message_.add("not in operation enabled after ");
        fault_message_.dec(board_->canopen.enable_timeout_ns / 1'000'000).add(" ms (state: ");
        fault_message_.add(drive_state_name(st)).add(')');
        have_message = true;
      }
    }
  }
  if (enabled()) reached_enabled_ = true;
  step_homing();
}

void CanopenMaster::enable() {
  // A new attempt (and a new enable timeout) unless one is already under way.
  if (target_ != DriveTarget::kOperationEnabled || reached_enabled_) {
    enable_started_ns_ = now_ns_;
    reached_enabled_ = false;
  }
  target_ = DriveTarget::kOperationEnabled;
  for (std::size_t i = 0; i < n_; ++i) {
    drives_[i].v.emcy_latched = false;  // enable() is the fault reset
    drives_[i].reset_allowed = true;
  }
}

void CanopenMaster::reset_faults() {
  for (std::size_t i = 0; i < n_; ++i) {
    drives_[i].v.emcy_latched = false;
    drives_[i].reset_allowed = true;
  }
}

void CanopenMaster::disable() {
  target_ = DriveTarget::kDisabled;
  if (homing_ == HomingPhase::kSwitching || homing_ == HomingPhase::kRunning) {
    homing_message_.clear();
    homing_message_.add("homing stopped: drives disabled");
    finish_homing(HomingPhase::kFailed);
  }
}

void CanopenMaster::quick_stop() {
  target_ = DriveTarget::kQuickStop;
  if (homing_ == HomingPhase::kSwitching || homing_ == HomingPhase::kRunning) {
    homing_message_.clear();
    homing_message_.add("homing stopped: quick stop");
    finish_homing(HomingPhase::kFailed);
  }
}

bool CanopenMaster::enabled() const {
  if (target_ != DriveTarget::kOperationEnabled || n_ == 0) return false;
  for (std::size_t i = 0; i < n_; ++i) {
    const Drive& d = drives_[i];
    if (decode_statusword(d.v.statusword) != DriveState::kOperationEnabled) return false;
    if (watching_ && now_ns_ - d.last_tpdo1_ns > tpdo1_limit_ns_) return false;  // stale state
  }
  return true;
}

void CanopenMaster::read(std::span<fw::JointFeedback> out) const {
  for (std::size_t i = 0; i < out.size() && i < n_; ++i) {
    const Drive& d = drives_[i];
    fw::JointFeedback& fb = out[i];
    fb.position = static_cast<double>(d.v.position_counts) / d.counts_per_ju;
    fb.velocity = static_cast<double>(d.v.velocity_counts_s) / d.counts_per_ju;
    fb.effort = static_cast<double>(d.v.torque_permille) * d.effort_per_permille;
    const DriveState st = decode_statusword(d.v.statusword);
    fb.fault =
        d.v.has_tpdo1 && (st == DriveState::kFault || st == DriveState::kFaultReactionActive);
    const std::int64_t hb_limit = board_->watchdogs.drive_heartbeat_ns;
    fb.alive = !watching_ || (now_ns_ - d.last_heartbeat_ns <= hb_limit &&
                              now_ns_ - d.last_tpdo1_ns <= tpdo1_limit_ns_ &&
                              now_ns_ - d.last_tpdo2_ns <= tpdo2_limit_ns_ &&
                              d.v.nmt_state == static_cast<std::uint8_t>(NmtState::kOperational));
  }
}

void CanopenMaster::write(std::span<const fw::JointCommand> cmds) {
  if (!enabled() || homing_ == HomingPhase::kSwitching || homing_ == HomingPhase::kRunning) return;
  for (std::size_t i = 0; i < cmds.size() && i < n_; ++i) {
    Drive& d = drives_[i];
    const fw::JointCommand& c = cmds[i];
    switch (d.mode) {
      case fw::DriveMode::kPosition:
        d.command = saturate<std::int32_t>(c.position * d.counts_per_ju);
        break;
      case fw::DriveMode::kVelocity: {
        const double q = static_cast<double>(d.v.position_counts) / d.counts_per_ju;
        const double v = c.velocity + d.kp * (c.position - q);  // [ju/s]
        d.command = saturate<std::int32_t>(v * d.counts_per_ju);
        break;
      }
      case fw::DriveMode::kTorque:
        d.command = d.effort_per_permille > 0.0
                        ? saturate<std::int16_t>(c.effort / d.effort_per_permille)
                        : 0;
        break;
    }
    d.commanded = true;
  }
}

}  // namespace sonoservo::canopen
