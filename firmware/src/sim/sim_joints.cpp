#include "sim/sim_joints.hpp"

#include <algorithm>
#include <cmath>

namespace sonoservo::fw {
namespace {

constexpr double kTwoPi = 6.283185307179586;

/// Acceleration per unit effort: 1/J [rad/s² per N·m] for a revolute joint; for a prismatic one
/// a = F/m [m/s²] = 1000·F/m [mm/s²].
double accel_per_effort(const SimJoint& j) {
  const double inertia = std::max(j.p.inertia, 1e-12);
  return j.type == JointType::kPrismatic ? 1000.0 / inertia : 1.0 / inertia;
}

double sign(double x) {
  return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}

}  // namespace

SimJointsConfig sim_config_from_board(const Board& board) {
  SimJointsConfig cfg;
  cfg.n_joints = std::min(board.n_joints, kMaxJoints);
  for (std::size_t i = 0; i < cfg.n_joints; ++i) {
    const JointConfig& jc = board.joints[i];
    SimJoint& sj = cfg.joint[i];
    sj.type = jc.type;
    sj.mode = jc.drive_mode;
    sj.p = jc.sim;
    sj.q_min = jc.range.min - jc.sim.end_stop_margin;
    sj.q_max = jc.range.max + jc.sim.end_stop_margin;
  }
  return cfg;
}

SimJoints::SimJoints(const SimJointsConfig& cfg) : cfg_(cfg) {
  cfg_.n_joints = std::min(cfg_.n_joints, kMaxJoints);
  cfg_.max_substep_ns = std::max<std::int64_t>(cfg_.max_substep_ns, 1000);
  reset(JointVector::Zero());
}

void SimJoints::reset(const JointVector& q) {
  for (std::size_t i = 0; i < cfg_.n_joints; ++i) {
    const SimJoint& j = cfg_.joint[i];
    State& s = s_[i];
    const SimFault keep = s.fault;
    s = State{};
    s.fault = keep;
    s.q = std::clamp(q(static_cast<Eigen::Index>(i)), j.q_min, j.q_max);
    s.q_meas = quantise(i, s.q);
    s.q_meas_prev = s.q_meas;
    s.cmd_q = s.q;
  }
}

bool SimJoints::command_effort(std::size_t i, double effort) {
  if (i >= cfg_.n_joints || cfg_.joint[i].mode != DriveMode::kTorque) return false;
  if (!std::isfinite(effort)) effort = 0.0;
  s_[i].cmd_effort = effort;
  return true;
}

bool SimJoints::command_position(std::size_t i, double q_ref, double v_ref) {
  if (i >= cfg_.n_joints || cfg_.joint[i].mode == DriveMode::kTorque) return false;
  if (!std::isfinite(q_ref) || !std::isfinite(v_ref)) return false;
  s_[i].cmd_q = q_ref;
  s_[i].cmd_v = v_ref;
  return true;
}

double SimJoints::quantise(std::size_t i, double q) const {
  const double quantum = cfg_.joint[i].p.encoder_quantum;
  if (quantum <= 0.0) return q;
  return quantum * std::round(q / quantum);
}

void SimJoints::substep(std::size_t i, double dt_s) {
  const SimJoint& j = cfg_.joint[i];
  State& s = s_[i];
  const double k = accel_per_effort(j);

  // Motor effort.
  double motor = 0.0;
  switch (s.fault) {
    case SimFault::kDriveOff:
      motor = 0.0;
      break;
    case SimFault::kRunaway:
      motor = j.p.effort_max;
      break;
    case SimFault::kNone:
    case SimFault::kEncoderFrozen:
    case SimFault::kNoHeartbeat:
      if (j.mode == DriveMode::kTorque) {
        motor = s.cmd_effort;
      } else {
        // The drive's own position loop: a PD placing the closed-loop poles at ω, ζ.
        const double w = kTwoPi * j.p.position_loop_hz;
        const double kp = w * w / k;
        const double kd = 2.0 * j.p.position_loop_damping * w / k;
        motor = kp * (s.cmd_q - s.q) + kd * (s.cmd_v - s.v);
      }
      break;
  }
  motor = std::clamp(motor, -j.p.effort_max, j.p.effort_max);
  s.applied = motor;

  const double drive = motor + s.disturbance;
  const double breakaway = std::max(j.p.stiction, j.p.coulomb);
  const double damp = 1.0 + dt_s * k * j.p.viscous;  // implicit viscous term

  double v_new = 0.0;
  if (s.v == 0.0) {
    // At rest: stays stuck until the drive exceeds the breakaway effort.
    if (std::abs(drive) > breakaway) {
      v_new = dt_s * k * (drive - sign(drive) * j.p.coulomb) / damp;
    }
  } else {
    v_new = (s.v + dt_s * k * (drive - sign(s.v) * j.p.coulomb)) / damp;
    // Friction cannot reverse the motion: crossing zero means the joint stopped in this step.
    if (v_new * s.v < 0.0) v_new = 0.0;
  }

  double q_new = s.q + dt_s * v_new;  // semi-implicit: position from the new velocity
  if (q_new > j.q_max) {
    q_new = j.q_max;
    v_new = std::min(v_new, 0.0);
  } else if (q_new < j.q_min) {
    q_new = j.q_min;
    v_new = std::max(v_new, 0.0);
  }
  s.q = q_new;
  s.v = v_new;
}

void SimJoints::step(std::int64_t dt_ns) {
  if (dt_ns <= 0) return;
  const std::int64_t n_sub = (dt_ns + cfg_.max_substep_ns - 1) / cfg_.max_substep_ns;
  const double dt_s = static_cast<double>(dt_ns) * 1e-9;
  const double h_s = dt_s / static_cast<double>(n_sub);
  for (std::size_t i = 0; i < cfg_.n_joints; ++i) {
    for (std::int64_t k = 0; k < n_sub; ++k) substep(i, h_s);
    State& s = s_[i];
    if (s.fault == SimFault::kNoHeartbeat) continue;  // the reading stays stale
    if (s.fault != SimFault::kEncoderFrozen) s.q_meas = quantise(i, s.q);
    s.v_meas = (s.q_meas - s.q_meas_prev) / dt_s;
    s.q_meas_prev = s.q_meas;
  }
}

SimReading SimJoints::read(std::size_t i) const {
  SimReading r;
  if (i >= cfg_.n_joints) {
    r.alive = false;
    return r;
  }
  const State& s = s_[i];
  r.position = s.q_meas;
  r.velocity = s.v_meas;
  r.effort = s.applied;
  r.fault = s.fault == SimFault::kDriveOff;
  r.alive = s.fault != SimFault::kNoHeartbeat;
  return r;
}

void SimJoints::set_fault(std::size_t i, SimFault f) {
  if (i < cfg_.n_joints) s_[i].fault = f;
}

SimFault SimJoints::fault(std::size_t i) const {
  return i < cfg_.n_joints ? s_[i].fault : SimFault::kNone;
}

double SimJoints::true_position(std::size_t i) const {
  return i < cfg_.n_joints ? s_[i].q : 0.0;
}

double SimJoints::true_velocity(std::size_t i) const {
  return i < cfg_.n_joints ? s_[i].v : 0.0;
}

void SimJoints::set_disturbance(std::size_t i, double effort) {
  if (i < cfg_.n_joints && std::isfinite(effort)) s_[i].disturbance = effort;
}

}  // namespace sonoservo::fw
