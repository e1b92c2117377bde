#include "app/point_controller.hpp"

#include <algorithm>
#include <cmath>

namespace sonoservo::fw {

using protocol::CommandCode;
using protocol::FaultCode;
using protocol::Mode;
using protocol::Reason;

PointController::PointController(const PointControllerConfig& cfg)
    : cfg_(cfg), pos_(cfg.home_mm), target_(cfg.home_mm) {}

bool PointController::inside(const std::array<double, 3>& p) const {
  for (std::size_t i = 0; i < 3; ++i) {
    if (p[i] < cfg_.box_min_mm[i] || p[i] > cfg_.box_max_mm[i]) return false;
  }
  return true;
}

void PointController::move_to(const std::array<double, 3>& p) {
  target_ = p;
  speed_limit_ = cfg_.max_speed_mm_s;
  mode_ = Mode::kMoving;
}

CommandOutcome PointController::on_command(const protocol::Command& c, std::int64_t now_ns) {
  const bool powered = mode_ != Mode::kOff;
  const bool latched = (faults_ & ~(1U << static_cast<unsigned>(FaultCode::kTargetInvalid))) != 0;
  switch (c.code) {
    case CommandCode::kStartup:
      if (powered) return {Reason::kIllegalInState};
      mode_ = Mode::kIdle;
      target_ = pos_;
      vel_ = {};
      return {};
    case CommandCode::kShutdown:
      mode_ = Mode::kOff;
      vel_ = {};
      target_ = pos_;
      return {};
    case CommandCode::kStop:
      if (!powered) return {Reason::kIllegalInState};
      mode_ = Mode::kHolding;
      target_ = pos_;
      return {};
    case CommandCode::kFaultReset:
      faults_ = 0;
      if (mode_ == Mode::kFault) mode_ = Mode::kHolding;
      return {};
    case CommandCode::kGetState:
    case CommandCode::kSetPort:
      return {};
    default:
      break;
  }
  if (!powered) return {Reason::kIllegalInState};
  if (latched) return {Reason::kFaultActive};
  switch (c.code) {
    case CommandCode::kHome:
      move_to(cfg_.home_mm);
      homed_ = true;
      return {};
    case CommandCode::kWorkspaceView:
      move_to(cfg_.view_mm);
      return {};
    case CommandCode::kFollow:
      mode_ = Mode::kFollowing;
      have_goal_ = false;
      target_ = pos_;
      last_goal_ns_ = now_ns;
      return {};
    case CommandCode::kMoveCartesian:
    case CommandCode::kMoveJoint: {
      // The point robot's three joints are its Cartesian axes.
      if (c.arg_count < 3) return {Reason::kBadArguments};
      const std::array<double, 3> p{c.args[0], c.args[1], c.args[2]};
      if (!inside(p)) return {Reason::kOutsideWorkspace};
      move_to(p);
      return {};
    }
    default:
      return {Reason::kUnknownCommand};
  }
}

Reason PointController::on_goal(const protocol::Goal& g, std::int64_t now_ns) {
  if (mode_ != Mode::kFollowing && mode_ != Mode::kHolding) return Reason::kIllegalInState;
  if (have_goal_ && g.goal_id <= last_goal_id_) return Reason::kStaleGoal;
  if (g.frame != protocol::FrameId::kRobotBase) return Reason::kUnknownFrame;
  last_goal_id_ = g.goal_id;
  have_goal_ = true;
  last_goal_ns_ = now_ns;
  target_valid_ = g.target_valid;
  if (!g.target_valid) {
    // Marker lost: hold where we are until a valid target comes back.
    raise(FaultCode::kTargetInvalid);
    target_ = pos_;
    if (mode_ == Mode::kFollowing) mode_ = Mode::kHolding;
    return Reason::kNone;
  }
  const std::array<double, 3> p{g.position_mm[0], g.position_mm[1], g.position_mm[2]};
  if (!inside(p)) {
    raise(FaultCode::kWorkspace);
    target_ = pos_;
    mode_ = Mode::kHolding;
    return Reason::kOutsideWorkspace;
  }
  if ((faults_ & (1U << static_cast<unsigned>(FaultCode::kWorkspace))) != 0) {
    return Reason::kFaultActive;
  }
  clear(FaultCode::kTargetInvalid);
  clear(FaultCode::kGoalStale);
  if (mode_ == Mode::kHolding) mode_ = Mode::kFollowing;
  target_ = p;
  speed_limit_ = g.speed_limit_mm_s > 0.F
                     ? std::min<double>(g.speed_limit_mm_s, cfg_.max_speed_mm_s)
                     : cfg_.max_speed_mm_s;
  return Reason::kNone;
}

void PointController::on_session_opened() {
  if (mode_ == Mode::kFollowing || mode_ == Mode::kMoving) {
    mode_ = Mode::kHolding;
    target_ = pos_;
  }
  have_goal_ = false;
}

void PointController::step(std::int64_t now_ns, double dt_s, std::int64_t last_rx_ns) {
  const bool active =
      mode_ == Mode::kFollowing || mode_ == Mode::kMoving || mode_ == Mode::kHolding;
  const std::int64_t silent = now_ns - last_rx_ns;
  if (active && silent > cfg_.stop_timeout_ns) {
    raise(FaultCode::kLinkDead);
    mode_ = Mode::kOff;  // controlled stop, then drives disabled
    vel_ = {};
    target_ = pos_;
  } else if ((mode_ == Mode::kFollowing || mode_ == Mode::kMoving) &&
             silent > cfg_.hold_timeout_ns) {
    raise(FaultCode::kLinkLost);
    mode_ = Mode::kHolding;
    target_ = pos_;
  }
  if (mode_ == Mode::kFollowing && now_ns - last_goal_ns_ > cfg_.goal_stale_ns) {
    raise(FaultCode::kGoalStale);
    mode_ = Mode::kHolding;
    target_ = pos_;
  }
  if (mode_ == Mode::kOff || dt_s <= 0.0) return;

  // Velocity toward the target, limited in speed and acceleration.
  std::array<double, 3> d{};
  double dist = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    d[i] = target_[i] - pos_[i];
    dist += d[i] * d[i];
  }
  dist = std::sqrt(dist);
  const double speed =
      std::min(speed_limit_ > 0.0 ? speed_limit_ : cfg_.max_speed_mm_s, cfg_.gain_per_s * dist);
  const double max_dv = cfg_.max_accel_mm_s2 * dt_s;
  for (std::size_t i = 0; i < 3; ++i) {
    const double want = dist > 1e-9 ? speed * d[i] / dist : 0.0;
    vel_[i] += std::clamp(want - vel_[i], -max_dv, max_dv);
    pos_[i] += vel_[i] * dt_s;
  }
  if (mode_ == Mode::kMoving && dist < 0.01) mode_ = Mode::kIdle;
}

protocol::State PointController::state(std::int64_t now_ns) const {
  protocol::State s;
  s.time_ns = now_ns;
  s.last_goal_id = last_goal_id_;
  s.active_faults = faults_;
  s.mode = mode_;
  s.flags = static_cast<std::uint8_t>((homed_ ? protocol::state_flags::kHomed : 0) |
                                      (mode_ != Mode::kOff ? protocol::state_flags::kEnabled : 0) |
                                      (target_valid_ ? protocol::state_flags::kTargetValid : 0));
  s.n_joints = 3;
  for (std::size_t i = 0; i < 3; ++i) {
    s.tip_position_mm[i] = static_cast<float>(pos_[i]);
    s.joint_position[i] = static_cast<float>(pos_[i]);
    s.joint_velocity[i] = static_cast<float>(vel_[i]);
  }
  return s;
}

}  // namespace sonoservo::fw
