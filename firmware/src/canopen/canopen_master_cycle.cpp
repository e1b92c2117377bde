// CanopenMaster, the sending half: RPDOs with the CiA 402 power sequence, SYNC, drive homing.
#include "canopen/canopen_master.hpp"
#include "canopen/cob_id.hpp"
#include "canopen/pdo_config.hpp"

namespace sonoservo::canopen {

std::size_t CanopenMaster::build_cycle_frames(std::span<can::CanFrame> out) {
  std::size_t k = 0;
  const bool homing_active = homing_ == HomingPhase::kSwitching || homing_ == HomingPhase::kRunning;
  for (std::size_t i = 0; i < n_ && k < out.size(); ++i) {
    Drive& d = drives_[i];
    const DriveState st = decode_statusword(d.v.statusword);
    std::uint16_t cw = controlword::kDisableVoltage;
    if (d.v.has_tpdo1) {
      // Without feedback the master has no state to step from: it keeps the drive off.
      cw = controlword_toward(st, target_, d.v.controlword);
    }
    if (st == DriveState::kOperationEnabled) d.reset_allowed = false;
    if (st == DriveState::kFault && !d.reset_allowed) cw = controlword::kDisableVoltage;
    if (target_ == DriveTarget::kDisabled && d.reset_allowed && d.v.has_tpdo1) {
      // reset_faults() while off: rising edges of bit 7 until the drive has left fault.
      if (st == DriveState::kFault) {
        cw = (d.v.controlword & controlword::kFaultReset) != 0 ? controlword::kDisableVoltage
                                                               : controlword::kFaultReset;
      } else if (st != DriveState::kFaultReactionActive) {
        d.reset_allowed = false;
      }
    }
    d.v.mode_command = static_cast<std::int8_t>(homing_active ? OpMode::kHoming : d.cyclic_mode);
    if (homing_ == HomingPhase::kRunning) cw |= controlword::kHomingStart;
    const bool operating = st == DriveState::kOperationEnabled &&
                           target_ == DriveTarget::kOperationEnabled && !homing_active;
    if (!operating) d.commanded = false;
    std::int32_t target = 0;
    if (d.commanded) {
      target = d.command;
    } else if (d.mode == fw::DriveMode::kPosition) {
      target = d.v.position_counts;  // hold where the drive is: nothing jumps when it enables
    }
    d.v.controlword = cw;
    d.v.target = target;

    can::CanFrame& f = out[k++];
    f = can::CanFrame{};
    f.id = kRpdo1Base + d.v.node;
    f.len = rpdo1_length(d.mode);
    f.data[0] = static_cast<std::uint8_t>(cw & 0xFFU);
    f.data[1] = static_cast<std::uint8_t>(cw >> 8);
    const auto t = static_cast<std::uint32_t>(target);
    if (d.mode == fw::DriveMode::kTorque) {
      f.data[2] = static_cast<std::uint8_t>(t & 0xFFU);
      f.data[3] = static_cast<std::uint8_t>((t >> 8) & 0xFFU);
      f.data[4] = static_cast<std::uint8_t>(d.v.mode_command);
    } else {
      for (std::size_t b = 0; b < 4; ++b) f.data[2 + b] = static_cast<std::uint8_t>(t >> (8 * b));
      f.data[6] = static_cast<std::uint8_t>(d.v.mode_command);
    }
  }
  if (k < out.size()) out[k++] = sync_frame();
  return k;
}

bool CanopenMaster::start_homing() {
  if (board_->canopen.homing != fw::HomingKind::kDrive) return false;
  if (homing_ == HomingPhase::kSwitching || homing_ == HomingPhase::kRunning) return true;
  homing_message_.clear();
  if (!enabled()) {
    homing_message_.add("homing needs every drive in operation enabled");
    homing_ = HomingPhase::kFailed;
    return true;
  }
  homing_ = HomingPhase::kSwitching;
  homing_started_ns_ = now_ns_;
  for (std::size_t i = 0; i < n_; ++i) {
    Drive& d = drives_[i];
    d.homed = false;
    d.homing_seen_clear = false;
    d.homing_cycles = 0;
  }
  return true;
}

int CanopenMaster::homing_state() const {
  switch (homing_) {
    case HomingPhase::kIdle:
      return 0;
    case HomingPhase::kSwitching:
    case HomingPhase::kRunning:
      return 1;
    case HomingPhase::kDone:
      return 2;
    case HomingPhase::kFailed:
      break;
  }
  return -1;
}

void CanopenMaster::finish_homing(HomingPhase phase) {
  homing_ = phase;
  for (std::size_t i = 0; i < n_; ++i) drives_[i].commanded = false;  // hold where homed
}

void CanopenMaster::step_homing() {
  if (homing_ != HomingPhase::kSwitching && homing_ != HomingPhase::kRunning) return;
  const auto homing_mode = static_cast<std::int8_t>(OpMode::kHoming);
  if (now_ns_ - homing_started_ns_ > board_->canopen.homing_timeout_ns) {
    homing_message_.clear();
    homing_message_.add("homing timed out after ");
    homing_message_.dec(board_->canopen.homing_timeout_ns / 1'000'000).add(" ms:");
    for (std::size_t i = 0; i < n_; ++i) {
      if (!drives_[i].homed) homing_message_.add(" joint ").udec(i);
    }
    homing_message_.add(" not homed");
    return finish_homing(HomingPhase::kFailed);
  }
  bool all_in_mode = true;
  bool all_homed = true;
  for (std::size_t i = 0; i < n_; ++i) {
    Drive& d = drives_[i];
    const std::uint16_t sw = d.v.statusword;
    if (decode_statusword(sw) != DriveState::kOperationEnabled) {
      homing_message_.clear();
      homing_message_.add("homing failed: joint ").udec(i).add(" (node ").udec(d.v.node);
      homing_message_.add(") left operation enabled (")
          .add(drive_state_name(decode_statusword(sw)));
      homing_message_.add(')');
      return finish_homing(HomingPhase::kFailed);
    }
    if (d.v.mode_display != homing_mode) {
      all_in_mode = false;
      all_homed = false;
      continue;
    }
    if (homing_ != HomingPhase::kRunning) continue;
    ++d.homing_cycles;
    if ((sw & statusword::kHomingError) != 0) {
      homing_message_.clear();
      homing_message_.add("homing failed: joint ").udec(i).add(" '");
      homing_message_.add(board_->joints[i].name.view()).add("' (node ").udec(d.v.node);
      homing_message_.add(") reports a homing error (statusword ").hex(sw, 4).add(')');
      return finish_homing(HomingPhase::kFailed);
    }
    const bool attained =
        (sw & statusword::kHomingAttained) != 0 && (sw & statusword::kTargetReached) != 0;
    if (!attained) d.homing_seen_clear = true;
    // A statusword from before the start edge may still say "attained": accept it only once the
    // bit was seen clear, or after the PDO round trip (RPDO → SYNC → TPDO) has surely passed.
    if (attained && (d.homing_seen_clear || d.homing_cycles >= 3)) d.homed = true;
    if (!d.homed) all_homed = false;
  }
  if (homing_ == HomingPhase::kSwitching) {
    if (all_in_mode) homing_ = HomingPhase::kRunning;  // bit 4 rises with the next RPDO
    return;
  }
  if (all_homed) {
    homing_message_.clear();
    homing_message_.add("homing done");
    finish_homing(HomingPhase::kDone);
  }
}

}  // namespace sonoservo::canopen
