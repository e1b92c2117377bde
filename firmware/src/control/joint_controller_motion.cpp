// JointController, motion part: joint-space and Cartesian moves, the path and the in-loop
// inverse kinematics of each cycle, and the joint commands (see joint_controller.hpp).
#include <algorithm>
#include <cmath>

#include "control/joint_controller.hpp"

namespace sonoservo::fw {

using protocol::FaultCode;

namespace {

PathLimits joint_limits(const JointConfig& j) {
  // Joint-space moves: the joint's velocity and acceleration limits; jerk 10× acceleration
  // per second (reaches full acceleration in 0.1 s).
  return PathLimits{j.velocity_max, j.acceleration_max, 10.0 * j.acceleration_max};
}

Eigen::Vector3d scalar(double x) {
  return {x, 0.0, 0.0};
}

}  // namespace

JointController::JointController(const Board& board, const Kinematics& kin, JointBus& bus)
    : board_(board),
      kin_(kin),
      bus_(bus),
      supervisor_(safety_config_from_board(board)),
      path_(board.path, board.path_law),
      n_(board.n_joints),
      port_(board.port) {
  hold_on_stall_ = n_ > 0;
  for (std::size_t i = 0; i < n_; ++i) {
    joint_path_[i] = JerkLimitedPath(joint_limits(board.joints[i]));
    // Position drives stand at the last setpoint when the loop stalls; velocity and torque
    // drives keep moving on the last command.
    hold_on_stall_ = hold_on_stall_ && board.joints[i].drive_mode == DriveMode::kPosition;
  }
  bus_.read(std::span(feedback_.data(), n_));
  for (std::size_t i = 0; i < n_; ++i) {
    q_meas_[static_cast<Eigen::Index>(i)] = feedback_[i].position;
  }
  sync_to_measured();
}

void JointController::sync_to_measured() {
  q_ref_ = q_meas_;
  qd_ref_.setZero();
  qdd_ref_.setZero();
  tool_ref_mm_ = kin_.forward(q_meas_).position_mm;
  tool_vel_ref_mm_s_.setZero();
  dt_prev_s_ = 0.0;
  ik_misses_ = 0;
  path_.reset(tool_ref_mm_);
  for (std::size_t i = 0; i < n_; ++i) {
    joint_path_[i].reset(scalar(q_meas_[static_cast<Eigen::Index>(i)]));
  }
  space_ = Space::kNone;
}

void JointController::start_joint_move(const JointVector& target) {
  bool at_rest = space_ != Space::kJoint;
  if (space_ == Space::kJoint) at_rest = motion_settled();
  if (at_rest) {
    // Joint speeds are scaled so that the tool point stays under the Cartesian speed limit:
    // its speed is at most Σ lever_i·|q̇_i|, with lever_i the tool-point Jacobian column norm
    // (the larger of start and target, with a 25 % margin for the poses in between).
    const auto j0 = kin_.position_jacobian(q_ref_);
    const auto j1 = kin_.position_jacobian(target);
    double tool_speed = 0.0;
    for (std::size_t i = 0; i < n_; ++i) {
      const auto c = static_cast<Eigen::Index>(i);
      const double lever = 1.25 * std::max(j0.col(c).norm(), j1.col(c).norm());
      tool_speed += lever * board_.joints[i].velocity_max;
    }
    const double cap = 0.9 * board_.safety.cartesian_speed_max_mm_s;
    const double scale = tool_speed > cap ? cap / tool_speed : 1.0;
    for (std::size_t i = 0; i < n_; ++i) {
      PathLimits lim = joint_limits(board_.joints[i]);
      lim.v_max_mm_s *= scale;
      joint_path_[i] = JerkLimitedPath(lim, scalar(q_ref_[static_cast<Eigen::Index>(i)]));
    }
  }
  for (std::size_t i = 0; i < n_; ++i) {
    joint_path_[i].retarget(scalar(target[static_cast<Eigen::Index>(i)]));
  }
  space_ = Space::kJoint;
}

bool JointController::start_cartesian_move(const Eigen::Vector3d& tool_target_mm,
                                           double speed_mm_s) {
  if (space_ != Space::kCartesian) path_.reset(kin_.forward(q_ref_).position_mm);
  const double v = speed_mm_s > 0.0 ? speed_mm_s : board_.path.v_max_mm_s;
  if (path_.retarget(tool_target_mm, v) != PathStatus::kOk) return false;
  space_ = Space::kCartesian;
  return true;
}

void JointController::brake() {
  if (space_ == Space::kCartesian) path_.hold();
  if (space_ == Space::kJoint) {
    for (std::size_t i = 0; i < n_; ++i) joint_path_[i].hold();
  }
}

bool JointController::motion_settled() const {
  if (space_ == Space::kCartesian) return path_.settled();
  if (space_ == Space::kJoint) {
    for (std::size_t i = 0; i < n_; ++i) {
      if (!joint_path_[i].settled()) return false;
    }
  }
  return true;
}

void JointController::run_motion(double dt_s) {
  const JointVector q_prev = q_ref_;
  const JointVector qd_prev = qd_ref_;
  if (space_ == Space::kJoint) {
    for (std::size_t i = 0; i < n_; ++i) {
      q_ref_[static_cast<Eigen::Index>(i)] = joint_path_[i].step(dt_s).position_mm.x();
    }
    tool_ref_mm_ = kin_.forward(q_ref_).position_mm;
  } else if (space_ == Space::kCartesian) {
    track_path(dt_s);
  }
  qd_ref_ = (q_ref_ - q_prev) / dt_s;
  // qd_ref_ values are averages over their steps, whose midpoints are (dt + dt_prev)/2 apart;
  // dividing by dt alone would overstate the acceleration whenever the period jitters.
  const double dt_mid = 0.5 * (dt_s + (dt_prev_s_ > 0.0 ? dt_prev_s_ : dt_s));
  qdd_ref_ = (qd_ref_ - qd_prev) / dt_mid;
  dt_prev_s_ = dt_s;
  if (space_ == Space::kJoint) {
    tool_vel_ref_mm_s_ = kin_.position_jacobian(q_ref_) * qd_ref_;
  }
}

void JointController::track_path(double dt_s) {
  const PathSetpoint& sp = path_.step(dt_s);
  JointVector q;
  IkTarget ik;
  ik.position_mm = sp.position_mm;
  // The setpoint moved microns from the last one, whose joints seed the solve: the small
  // tracking budget suffices (goals were checked with the full one in on_goal/on_command).
  const IkResult r = kin_.track(ik, q_ref_, q);
  if (r.status == IkStatus::kOk || r.status == IkStatus::kNearSingular) {
    q_ref_ = q;
    tool_ref_mm_ = sp.position_mm;
    tool_vel_ref_mm_s_ = sp.velocity_mm_s;
    ik_misses_ = 0;
    return;
  }
  if (r.status == IkStatus::kNotConverged && ++ik_misses_ < kMaxIkMisses) {
    // Out of budget, still descending: never command the unconverged iterate, and do not
    // claim the path setpoint was reached. Dead-reckon instead: the joints keep the last good
    // joint velocity for this cycle (q_ref += q̇_ref·dt, so q̈_ref = 0 and no velocity step),
    // and the tool setpoint is where those joints put the tool (FK), not the path's. The
    // supervisor checks this setpoint like any other; the next cycle solves from it.
    q_ref_ += qd_ref_ * dt_s;
    tool_ref_mm_ = kin_.forward(q_ref_).position_mm;
    tool_vel_ref_mm_s_ = kin_.position_jacobian(q_ref_) * qd_ref_;
    return;
  }
  // The path left what the arm can reach (or the solve kept failing): keep the last reachable
  // setpoint and hold.
  Verdict v;
  supervisor_.raise(FaultCode::kJointLimit, v, r.position_error_mm);
  verdict_ = v;
  path_.reset(tool_ref_mm_);
  tool_vel_ref_mm_s_.setZero();
  ik_misses_ = 0;
  react(v);
}

void JointController::command_joints(double /*dt_s*/) {
  for (std::size_t i = 0; i < n_; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const JointConfig& j = board_.joints[i];
    JointCommand& cmd = command_[i];
    cmd.position = q_ref_[k];
    cmd.velocity = qd_ref_[k];
    if (j.drive_mode == DriveMode::kTorque) {
      const DriveGains& g = j.gains;
      const double sign = qd_ref_[k] > 0.0 ? 1.0 : (qd_ref_[k] < 0.0 ? -1.0 : 0.0);
      double u = g.kp * (q_ref_[k] - q_meas_[k]) + g.kd * (qd_ref_[k] - qd_meas_[k]) +
                 g.ff_inertia * qdd_ref_[k] + g.ff_viscous * qd_ref_[k] + g.ff_coulomb * sign;
      u = std::clamp(u, -j.effort_max, j.effort_max);
      cmd.effort = u;
      effort_[k] = u;
    } else {
      cmd.effort = 0.0;
      effort_[k] = 0.0;
    }
  }
  bus_.write(std::span<const JointCommand>(command_.data(), n_));
}

}  // namespace sonoservo::fw
