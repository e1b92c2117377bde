#include "sim_modbus/sim_drive_units.hpp"

#include <cmath>

namespace sonoservo::host {

namespace mb = fw::modbus;

namespace {

/// "target reached" window (sim3: 0.12 mm, above the drive loop's static friction error).
constexpr double kTargetWindowCounts = 100.0;
constexpr double kMovingCountsS = 50.0;  ///< "moving" above this speed

}  // namespace

SimDriveUnits::SimDriveUnits(const fw::Board& board, fw::WordOrder order)
    : board_(board),
      n_(board.n_joints < fw::kMaxJoints ? board.n_joints : fw::kMaxJoints),
      order_(order),
      plant_(fw::sim_config_from_board(board)) {
  unit_to_joint_.fill(-1);
  plant_.reset(board.home);
  for (std::size_t j = 0; j < n_; ++j) {
    unit_to_joint_[board.joints[j].bus_node_id] = static_cast<int>(j);
    drive_[j].cmd.mode = mb::mode_code(board.joints[j].drive_mode);
    drive_[j].cmd.target_position_counts =
        mb::ju_to_counts(board.joints[j], plant_.true_position(j));
    const auto c = mb::encode_command(drive_[j].cmd, order_);
    for (std::size_t k = 0; k < c.size(); ++k) image_[j][mb::kCommandStart + k] = c[k];
    refresh_status(j);
  }
}

std::uint8_t SimDriveUnits::check_write(std::size_t j, std::uint16_t addr, std::uint16_t count,
                                        const std::uint16_t* values) const {
  if (count == 0 || addr < mb::kCommandStart ||
      static_cast<unsigned>(addr) + count > mb::kCommandStart + mb::kCommandCount) {
    return 2;
  }
  if (addr <= mb::reg::kMode && mb::reg::kMode < addr + count) {
    const auto mode = values[mb::reg::kMode - addr];
    if (mode != static_cast<std::uint16_t>(mb::mode_code(board_.joints[j].drive_mode))) return 3;
  }
  return 0;
}

void SimDriveUnits::command_written(std::size_t j) {
  mb::CommandRegisters c{};
  for (std::size_t k = 0; k < c.size(); ++k) c[k] = image_[j][mb::kCommandStart + k];
  Drive& d = drive_[j];
  d.cmd = mb::decode_command(c, order_);
  const std::uint16_t rising = static_cast<std::uint16_t>(d.cmd.control & ~d.prev_control);
  d.prev_control = d.cmd.control;
  if ((rising & mb::control_bits::kFaultReset) != 0 && d.fault_code != 0) clear_drive_fault(j);
  if ((rising & mb::control_bits::kHome) != 0) d.homed = true;  // current position is home
  const bool want = (d.cmd.control & mb::control_bits::kEnable) != 0 &&
                    (d.cmd.control & mb::control_bits::kQuickStop) == 0;
  if (want && !d.enabled && d.fault_code == 0) d.setpoint = plant_.true_position(j);
  d.enabled = want && d.fault_code == 0;
}

void SimDriveUnits::step(std::int64_t dt_ns) {
  const double dt_s = static_cast<double>(dt_ns) * 1e-9;
  for (std::size_t j = 0; j < n_; ++j) {
    const fw::JointConfig& jc = board_.joints[j];
    Drive& d = drive_[j];
    if (!d.enabled) {
      if (jc.drive_mode == fw::DriveMode::kTorque) {
        plant_.command_effort(j, 0.0);
      } else {
        plant_.command_position(j, plant_.true_position(j));
      }
      continue;
    }
    const double v = mb::counts_to_ju(jc, d.cmd.target_velocity_counts_s);
    switch (jc.drive_mode) {
      case fw::DriveMode::kPosition:
        plant_.command_position(j, mb::counts_to_ju(jc, d.cmd.target_position_counts), v);
        break;
      case fw::DriveMode::kVelocity:
        d.setpoint += v * dt_s;
        plant_.command_position(j, d.setpoint, v);
        break;
      case fw::DriveMode::kTorque:
        plant_.command_effort(j, mb::permille_to_effort(jc, d.cmd.target_torque_permille));
        break;
    }
  }
  plant_.step(dt_ns);
  for (std::size_t j = 0; j < n_; ++j) refresh_status(j);
}

void SimDriveUnits::refresh_status(std::size_t j) {
  const fw::JointConfig& jc = board_.joints[j];
  const Drive& d = drive_[j];
  const fw::SimReading r = plant_.read(j);
  mb::DriveStatus s;
  s.actual_position_counts = mb::ju_to_counts(jc, r.position);
  s.actual_velocity_counts_s = mb::ju_to_counts(jc, r.velocity);
  s.actual_torque_permille = mb::effort_to_permille(jc, r.effort);
  s.fault_code = d.fault_code;
  if (d.fault_code == 0) s.status |= mb::status_bits::kReady;
  if (d.enabled) s.status |= mb::status_bits::kEnabled;
  if (d.fault_code != 0) s.status |= mb::status_bits::kFault;
  if (d.homed) s.status |= mb::status_bits::kHomed;
  const double err = static_cast<double>(d.cmd.target_position_counts) -
                     static_cast<double>(s.actual_position_counts);
  if (jc.drive_mode == fw::DriveMode::kPosition && std::fabs(err) <= kTargetWindowCounts) {
    s.status |= mb::status_bits::kTargetReached;
  }
  if (std::fabs(static_cast<double>(s.actual_velocity_counts_s)) > kMovingCountsS) {
    s.status |= mb::status_bits::kMoving;
  }
  const auto regs = mb::encode_status(s, order_);
  for (std::size_t k = 0; k < regs.size(); ++k) image_[j][mb::kStatusStart + k] = regs[k];
}

void SimDriveUnits::set_drive_fault(std::size_t j, std::uint16_t code) {
  if (j >= n_) return;
  drive_[j].fault_code = code == 0 ? 0x1000 : code;
  drive_[j].enabled = false;
  plant_.set_fault(j, fw::SimFault::kDriveOff);
  refresh_status(j);
}

void SimDriveUnits::clear_drive_fault(std::size_t j) {
  if (j >= n_) return;
  drive_[j].fault_code = 0;
  plant_.set_fault(j, fw::SimFault::kNone);
  refresh_status(j);
}

}  // namespace sonoservo::host
