#include "sim_drives/cia402_drive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sonoservo::host::sim_drives {
namespace {

constexpr std::uint8_t kDirtyControlword = 1U << 0;
constexpr std::uint8_t kDirtyMode = 1U << 1;
constexpr std::uint8_t kDirtyTarget = 1U << 2;
constexpr std::uint8_t kDirtyHeartbeat = 1U << 3;

std::uint8_t dirty_bit(std::uint16_t index) {
  switch (index) {
    case 0x6040:
      return kDirtyControlword;
    case 0x6060:
      return kDirtyMode;
    case 0x607A:
    case 0x60FF:
    case 0x6071:
      return kDirtyTarget;
    case 0x1017:
      return kDirtyHeartbeat;
    default:
      return 0;
  }
}

/// Error register 1001h for an EMCY error code (CiA 301: bit 0 generic, 1 current, 2 voltage,
/// 3 temperature, 4 communication).
std::uint8_t error_register_of(std::uint16_t code) {
  if (code == 0) return 0;
  std::uint8_t r = 0x01;
  switch (code >> 12) {
    case 0x2:
      r |= 0x02;
      break;
    case 0x3:
      r |= 0x04;
      break;
    case 0x4:
      r |= 0x08;
      break;
    case 0x8:
      r |= 0x10;
      break;
    default:
      break;
  }
  return r;
}

bool homing_method_valid(std::int32_t m) {
  return (m >= 1 && m <= 37) || (m >= -4 && m <= -1);
}

}  // namespace

bool FrameList::push(const can::CanFrame& f) {
  if (size_ == kCapacity) {
    ++dropped_;
    return false;
  }
  buf_[size_++] = f;
  return true;
}

Cia402Drive::Cia402Drive(const DriveConfig& cfg) : cfg_(cfg) {
  build_dictionary(od_);
}

double Cia402Drive::q_of_counts(std::int32_t counts) const {
  return static_cast<double>(counts) / counts_per_ju(cfg_) + home_offset_ju_;
}

std::int64_t Cia402Drive::interpolation_period_ns() const {
  const double value = od_.get(0x60C2, 1);
  const double exponent = od_.get_signed(0x60C2, 2);
  const double ns = value * std::pow(10.0, exponent) * 1e9;
  return std::max<std::int64_t>(static_cast<std::int64_t>(std::llround(ns)), 1);
}

bool Cia402Drive::mode_supported(std::int8_t mode) const {
  if (mode == 0) return true;  // no mode: the drive holds
  if (mode < 1 || mode > 32) return false;
  return (od_.get(0x6502) & (1U << static_cast<unsigned>(mode - 1))) != 0;
}

void Cia402Drive::send(const can::CanFrame& f, FrameList& out) {
  if (silent_) return;
  if (out.push(f)) ++counters_.frames_out;
}

void Cia402Drive::send_emcy(std::uint16_t code, std::uint8_t error_register, FrameList& out) {
  if (nmt_ == canopen::NmtState::kStopped || nmt_ == canopen::NmtState::kBootUp) return;
  can::CanFrame f;
  f.id = od_.get(0x1014) & 0x7FFU;
  f.len = 8;
  f.data[0] = static_cast<std::uint8_t>(code);
  f.data[1] = static_cast<std::uint8_t>(code >> 8);
  f.data[2] = error_register;
  send(f, out);
  ++counters_.emcy_sent;
}

void Cia402Drive::power_on(std::int64_t now_ns, fw::SimJoints& plant, FrameList& out) {
  reset(false, now_ns, plant, out);
}

void Cia402Drive::reset(bool communication_only, std::int64_t now_ns, fw::SimJoints& plant,
                        FrameList& out) {
  if (communication_only) {
    ObjectDictionary fresh;
    build_dictionary(fresh);
    for (const OdEntry& e : fresh.entries()) {
      if (e.index >= 0x1000 && e.index < 0x2000) {
        if (OdEntry* mine = od_.find(e.index, e.sub); mine != nullptr) *mine = e;
      }
    }
  } else {
    build_dictionary(od_);
    home_offset_ju_ = 0.0;
    homing_ = Homing::kIdle;
    mode_display_ = 0;
    last_controlword_ = 0;
    state_ = next_state(Cia402State::kNotReadyToSwitchOn, Cia402Command::kNone, false);
    update_actuals(plant);
    q_cmd_ = seg_start_ = seg_end_ = q_meas_;
  }
  sdo_.reset();
  rpdo_pending_ = {};
  tpdo_sync_count_ = {};
  dirty_ = 0;
  nmt_ = canopen::NmtState::kBootUp;
  can::CanFrame boot;
  boot.id = canopen::kHeartbeatBase + cfg_.node_id;
  boot.len = 1;
  boot.data[0] = static_cast<std::uint8_t>(canopen::NmtState::kBootUp);
  send(boot, out);
  ++counters_.boot_ups;
  nmt_ = canopen::NmtState::kPreOperational;
  next_heartbeat_ns_ = now_ns + static_cast<std::int64_t>(od_.get(0x1017)) * 1'000'000;
}

void Cia402Drive::receive(const can::CanFrame& f, std::int64_t now_ns, fw::SimJoints& plant,
                          FrameList& out) {
  if (f.extended || f.rtr || f.error) return;
  if (f.id == canopen::kNmtId) {
    on_nmt(f, now_ns, plant, out);
    return;
  }
  if (nmt_ == canopen::NmtState::kStopped) return;
  if (f.id == canopen::kSyncId) {
    ++counters_.frames_in;
    on_sync(now_ns, plant, out);
    return;
  }
  if (f.id == canopen::kSdoRxBase + cfg_.node_id) {
    ++counters_.frames_in;
    std::array<std::uint8_t, 8> resp{};
    if (sdo_.handle(f, od_, this, resp)) {
      can::CanFrame r;
      r.id = canopen::kSdoTxBase + cfg_.node_id;
      r.len = 8;
      r.data = resp;
      send(r, out);
    }
    process_dirty(now_ns, out);
    return;
  }
  if (nmt_ != canopen::NmtState::kOperational) return;
  for (std::size_t n = 0; n < kPdoCount; ++n) {
    const std::uint32_t cob = od_.get(pdo_comm_index(false, n), 1);
    if ((cob & kPdoInvalid) != 0 || (cob & 0x7FFU) != f.id) continue;
    ++counters_.frames_in;
    rpdo_buf_[n] = f;
    if (od_.get(pdo_comm_index(false, n), 2) >= 254) {  // event-driven: applied at once
      apply_rpdo(n, out);
      process_dirty(now_ns, out);
    } else {
      rpdo_pending_[n] = true;
    }
    return;
  }
}

void Cia402Drive::on_nmt(const can::CanFrame& f, std::int64_t now_ns, fw::SimJoints& plant,
                         FrameList& out) {
  if (f.len < 2 || (f.data[1] != 0 && f.data[1] != cfg_.node_id)) return;
  ++counters_.frames_in;
  switch (static_cast<canopen::NmtCommand>(f.data[0])) {
    case canopen::NmtCommand::kStart:
      nmt_ = canopen::NmtState::kOperational;
      break;
    case canopen::NmtCommand::kStop:
      nmt_ = canopen::NmtState::kStopped;
      break;
    case canopen::NmtCommand::kPreOperational:
      nmt_ = canopen::NmtState::kPreOperational;
      break;
    case canopen::NmtCommand::kResetNode:
      reset(false, now_ns, plant, out);
      break;
    case canopen::NmtCommand::kResetCommunication:
      reset(true, now_ns, plant, out);
      break;
  }
}

void Cia402Drive::on_sync(std::int64_t now_ns, fw::SimJoints& plant, FrameList& out) {
  if (nmt_ != canopen::NmtState::kOperational) return;
  // Inputs are sampled at the SYNC; outputs received before it take effect now.
  update_actuals(plant);
  for (std::size_t n = 0; n < kPdoCount; ++n) {
    const std::uint32_t cob = od_.get(pdo_comm_index(true, n), 1);
    if ((cob & kPdoInvalid) != 0) continue;
    const std::uint32_t type = od_.get(pdo_comm_index(true, n), 2);
    if (type == 252 || type == 253) continue;  // RTR only: not supported
    bool due = true;
    if (type >= 1 && type <= 240) due = (++tpdo_sync_count_[n] % type) == 0;
    if (due) send_tpdo(n, out);
  }
  bool applied = false;
  for (std::size_t n = 0; n < kPdoCount; ++n) {
    if (!rpdo_pending_[n]) continue;
    rpdo_pending_[n] = false;
    apply_rpdo(n, out);
    applied = true;
  }
  if (applied) process_dirty(now_ns, out);
}

void Cia402Drive::apply_rpdo(std::size_t n, FrameList& out) {
  std::array<PdoMapEntry, kMaxMapEntries> map{};
  const std::size_t count = od_.mapping(false, n, map);
  const can::CanFrame& f = rpdo_buf_[n];
  std::size_t need = 0;
  for (std::size_t k = 0; k < count; ++k) need += map[k].bits / 8U;
  if (f.len < need) {
    send_emcy(0x8210, static_cast<std::uint8_t>(od_.get(0x1001) | 0x11U),
              out);  // PDO too short: not processed
    return;
  }
  std::size_t offset = 0;
  for (std::size_t k = 0; k < count; ++k) {
    OdEntry* e = od_.find(map[k].index, map[k].sub);
    const std::size_t bytes = map[k].bits / 8U;
    if (e != nullptr && e->size == bytes) {
      std::copy_n(f.data.begin() + static_cast<std::ptrdiff_t>(offset), bytes, e->value.begin());
      dirty_ |= dirty_bit(map[k].index);
    }
    offset += bytes;
  }
  ++counters_.rpdo_applied;
}

void Cia402Drive::send_tpdo(std::size_t n, FrameList& out) {
  std::array<PdoMapEntry, kMaxMapEntries> map{};
  const std::size_t count = od_.mapping(true, n, map);
  can::CanFrame f;
  f.id = od_.get(pdo_comm_index(true, n), 1) & 0x7FFU;
  std::size_t offset = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const OdEntry* e = od_.find(map[k].index, map[k].sub);
    const std::size_t bytes = map[k].bits / 8U;
    if (e == nullptr || offset + bytes > 8) break;
    std::copy_n(e->value.begin(), bytes, f.data.begin() + static_cast<std::ptrdiff_t>(offset));
    offset += bytes;
  }
  f.len = static_cast<std::uint8_t>(offset);
  send(f, out);
  ++counters_.tpdo_sent;
}

std::uint32_t Cia402Drive::check_write(std::uint16_t index, std::uint8_t /*sub*/,
                                       std::uint32_t value) {
  if (index == 0x6060 &&
      !mode_supported(static_cast<std::int8_t>(static_cast<std::uint8_t>(value)))) {
    return abort_code::kValueRange;
  }
  return 0;
}

void Cia402Drive::written(std::uint16_t index, std::uint8_t /*sub*/) {
  dirty_ |= dirty_bit(index);
}

void Cia402Drive::process_dirty(std::int64_t now_ns, FrameList& out) {
  const std::uint8_t d = dirty_;
  dirty_ = 0;
  if ((d & kDirtyHeartbeat) != 0) {
    next_heartbeat_ns_ = now_ns + static_cast<std::int64_t>(od_.get(0x1017)) * 1'000'000;
  }
  if ((d & kDirtyMode) != 0) on_mode();
  if ((d & kDirtyControlword) != 0) on_controlword(now_ns, out);
  if ((d & kDirtyTarget) != 0) on_target(now_ns);
}

void Cia402Drive::on_mode() {
  const auto mode = static_cast<std::int8_t>(od_.get_signed(0x6060));
  if (mode == mode_display_ || !mode_supported(mode)) return;  // RPDO with a bad mode: ignored
  mode_display_ = mode;
  q_cmd_ = seg_start_ = seg_end_ = q_meas_;
}

void Cia402Drive::on_controlword(std::int64_t now_ns, FrameList& out) {
  const auto c = static_cast<std::uint16_t>(od_.get(0x6040));
  const std::uint16_t rising = c & static_cast<std::uint16_t>(~last_controlword_);
  last_controlword_ = c;
  Cia402Command cmd = decode_controlword(c);
  if (cmd == Cia402Command::kFaultReset && (rising & cw::kFaultReset) == 0) {
    cmd = Cia402Command::kNone;  // fault reset acts on the rising edge only
  }
  const Cia402State before = state_;
  const Cia402State after = next_state(state_, cmd, true);
  if (before == Cia402State::kFault && after != before) {
    od_.set(0x603F, 0, 0);
    od_.set(0x1001, 0, 0);
    send_emcy(0x0000, 0, out);  // error reset
  }
  if (after != before) enter(after, now_ns);
  if (state_ == Cia402State::kOperationEnabled && mode_display_ == op_mode::kHoming &&
      (rising & cw::kHomingStart) != 0) {
    homing_ = homing_method_valid(od_.get_signed(0x6098)) ? Homing::kRunning : Homing::kError;
    homing_t0_ns_ = now_ns;
  }
}

void Cia402Drive::on_target(std::int64_t now_ns) {
  if (mode_display_ != op_mode::kCsp) return;
  // Linear interpolation from the previous target to this one, as a drive's CSP interpolator
  // does. Starting from the interpolated setpoint instead (q_cmd_) would make each segment a
  // low-pass step whose lag depends on where the plant's 1 ms grid falls between SYNCs: a
  // grid just after the SYNC gives tens of ms of lag and a following-error fault.
  seg_start_ = seg_end_;
  seg_end_ = q_of_counts(od_.get_signed(0x607A));
  seg_t0_ns_ = now_ns;
}

void Cia402Drive::enter(Cia402State s, std::int64_t now_ns) {
  if (s == Cia402State::kOperationEnabled || s == Cia402State::kQuickStopActive) {
    if (state_ != Cia402State::kOperationEnabled && state_ != Cia402State::kQuickStopActive) {
      q_cmd_ = seg_start_ = seg_end_ = q_meas_;
      seg_t0_ns_ = now_ns;
    }
    if (s == Cia402State::kQuickStopActive) {
      q_cmd_ = seg_start_ = seg_end_ = q_meas_;  // stop where it is
    }
  }
  state_ = s;
}

void Cia402Drive::raise_emcy(std::uint16_t code, FrameList& out) {
  send_emcy(code, static_cast<std::uint8_t>(od_.get(0x1001) | error_register_of(code)), out);
}

void Cia402Drive::trip(std::uint16_t code, fw::SimJoints& plant, FrameList& out) {
  od_.set(0x603F, 0, code);
  od_.set(0x1001, 0, error_register_of(code == 0 ? 0x1000 : code));
  if (state_ != Cia402State::kFault) state_ = Cia402State::kFaultReactionActive;
  homing_ = homing_ == Homing::kRunning ? Homing::kError : homing_;
  plant.set_fault(cfg_.joint, fw::SimFault::kDriveOff);
  send_emcy(code, static_cast<std::uint8_t>(od_.get(0x1001)), out);
}

void Cia402Drive::step(std::int64_t now_ns, std::int64_t dt_ns, fw::SimJoints& plant,
                       FrameList& out) {
  const std::int64_t period_ns = static_cast<std::int64_t>(od_.get(0x1017)) * 1'000'000;
  if (period_ns > 0 && now_ns >= next_heartbeat_ns_) {
    next_heartbeat_ns_ += period_ns;
    if (next_heartbeat_ns_ <= now_ns) next_heartbeat_ns_ = now_ns + period_ns;
    if (!heartbeat_stopped_) {
      can::CanFrame hb;
      hb.id = canopen::kHeartbeatBase + cfg_.node_id;
      hb.len = 1;
      hb.data[0] = static_cast<std::uint8_t>(nmt_);
      send(hb, out);
      ++counters_.heartbeats;
    }
  }
  if (state_ == Cia402State::kFaultReactionActive) state_ = Cia402State::kFault;  // 14
  update_actuals(plant);
  command_plant(now_ns, dt_ns, plant);
}

}  // namespace sonoservo::host::sim_drives
