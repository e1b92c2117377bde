// The motion side of the simulated drive: statusword bits of the modes, the actual values
// (6064h, 606Ch, 6077h) from the plant, and the plant command of each mode (csp interpolation,
// csv integration, cst effort, homing).
#include <algorithm>
#include <cmath>

#include "sim_drives/cia402_drive.hpp"

namespace sonoservo::host::sim_drives {
namespace {

constexpr double kPi = 3.141592653589793;

std::uint32_t clamp_i32(double v) {
  const double c = std::clamp(std::round(v), -2147483648.0, 2147483647.0);
  return static_cast<std::uint32_t>(static_cast<std::int32_t>(c));
}

std::uint32_t clamp_i16(double v) {
  const double c = std::clamp(std::round(v), -32768.0, 32767.0);
  return static_cast<std::uint16_t>(static_cast<std::int16_t>(c));
}

}  // namespace

std::uint16_t Cia402Drive::statusword() const {
  std::uint16_t s = state_bits(state_);
  const double cpj = counts_per_ju(cfg_);
  if (mode_display_ == op_mode::kHoming) {
    if (homing_ == Homing::kDone) s |= sw::kOpMode12 | sw::kTargetReached;
    if (homing_ == Homing::kError) s |= sw::kOpMode13 | sw::kTargetReached;
    return s;
  }
  if (state_ != Cia402State::kOperationEnabled) return s;
  if (mode_display_ == op_mode::kCsp) {
    s |= sw::kOpMode12;
    const double err = std::abs(seg_end_ - q_meas_);
    if (err * cpj <= static_cast<double>(od_.get(0x6067))) s |= sw::kTargetReached;
    if (err > cfg_.following_error_max) s |= sw::kOpMode13;
  } else if (mode_display_ == op_mode::kCsv || mode_display_ == op_mode::kCst) {
    s |= sw::kOpMode12 | sw::kTargetReached;
  }
  return s;
}

void Cia402Drive::update_actuals(const fw::SimJoints& plant) {
  const fw::SimReading r = plant.read(cfg_.joint);
  q_meas_ = r.position;
  const double cpj = counts_per_ju(cfg_);
  od_.set(0x6064, 0, clamp_i32((r.position - home_offset_ju_) * cpj));
  od_.set(0x606C, 0, clamp_i32(r.velocity * cpj));
  const double permille = r.effort * motor_torque_per_effort(cfg_) * 1e6 /
                          static_cast<double>(std::max<std::uint32_t>(cfg_.rated_torque_mnm, 1));
  od_.set(0x6077, 0, clamp_i16(permille));
  od_.set(0x6061, 0, static_cast<std::uint8_t>(mode_display_));
  od_.set(0x6041, 0, statusword());
}

void Cia402Drive::command_plant(std::int64_t now_ns, std::int64_t dt_ns, fw::SimJoints& plant) {
  const std::size_t j = cfg_.joint;
  const bool powered =
      state_ == Cia402State::kOperationEnabled || state_ == Cia402State::kQuickStopActive;
  if (!powered) {
    plant.set_fault(j, fw::SimFault::kDriveOff);  // no torque: the joint coasts to rest
    q_cmd_ = seg_start_ = seg_end_ = q_meas_;
    return;
  }
  if (plant.fault(j) == fw::SimFault::kDriveOff) plant.set_fault(j, fw::SimFault::kNone);
  const double dt_s = static_cast<double>(dt_ns) * 1e-9;
  const double cpj = counts_per_ju(cfg_);
  const auto hold = [&] {
    if (cfg_.torque_plant) {
      plant.command_effort(j, 0.0);
    } else {
      plant.command_position(j, q_cmd_, 0.0);
    }
  };
  if (state_ == Cia402State::kQuickStopActive) {
    hold();
    return;
  }
  switch (mode_display_) {
    case op_mode::kCsp: {
      // The setpoint for the end of this step, on the line from the setpoint at the last
      // target towards the target, reached one interpolation period (60C2h) after it came.
      const double period = static_cast<double>(interpolation_period_ns());
      const double into = static_cast<double>(now_ns + dt_ns - seg_t0_ns_);
      const double alpha = std::clamp(into / period, 0.0, 1.0);
      q_cmd_ = seg_start_ + alpha * (seg_end_ - seg_start_);
      const double v = into <= period ? (seg_end_ - seg_start_) / (period * 1e-9) : 0.0;
      plant.command_position(j, q_cmd_, v);
      return;
    }
    case op_mode::kCsv: {
      const double v = static_cast<double>(od_.get_signed(0x60FF)) / cpj;
      q_cmd_ += v * dt_s;
      plant.command_position(j, q_cmd_, v);
      return;
    }
    case op_mode::kCst: {
      const double motor_nm = static_cast<double>(od_.get_signed(0x6071)) * 1e-3 *
                              static_cast<double>(cfg_.rated_torque_mnm) * 1e-3;
      plant.command_effort(j, motor_nm / motor_torque_per_effort(cfg_));
      return;
    }
    case op_mode::kHoming:
      break;
    default:
      hold();
      return;
  }
  // Homing: 35/37 set home where the joint stands after a short delay; other methods search
  // (a slow move in the negative direction, half a motor turn per second) and then set home.
  if (homing_ == Homing::kRunning) {
    const std::int32_t method = od_.get_signed(0x6098);
    const bool here = method == 35 || method == 37;
    if (!here && cfg_.torque_plant) {
      homing_ = Homing::kError;
    } else if (now_ns - homing_t0_ns_ >= (here ? cfg_.homing_delay_ns : cfg_.homing_move_ns)) {
      home_offset_ju_ = q_meas_ - static_cast<double>(od_.get_signed(0x607C)) / cpj;
      homing_ = Homing::kDone;
      q_cmd_ = q_meas_;
    } else if (!here) {
      const double v = -kPi / std::max(cfg_.gear_ratio, 1e-12);
      q_cmd_ += v * dt_s;
      plant.command_position(j, q_cmd_, v);
      return;
    }
  }
  hold();
}

}  // namespace sonoservo::host::sim_drives
