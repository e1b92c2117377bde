#include "control/joint_controller.hpp"

#include <algorithm>
#include <cmath>

namespace sonoservo::fw {

using protocol::CommandCode;
using protocol::FaultCode;
using protocol::Mode;
using protocol::Reaction;
using protocol::Reason;

SafetyConfig safety_config_from_board(const Board& b) {
  SafetyConfig c;
  c.n_joints = b.n_joints;
  for (std::size_t i = 0; i < b.n_joints; ++i) {
    const JointConfig& j = b.joints[i];
    c.joint[i].position = j.range;
    c.joint[i].velocity = j.velocity_max;
    c.joint[i].acceleration = j.acceleration_max;
    c.joint[i].torque = j.effort_max;
    c.joint[i].following_error = j.following_error_max;
  }
  c.workspace = b.workspace;
  c.cartesian_speed_mm_s = b.safety.cartesian_speed_max_mm_s;
  c.goal_step_mm = b.safety.goal_step_max_mm;
  c.force_limit_n = b.safety.force_threshold_n > 0.0 ? b.safety.force_threshold_n : 1e12;
  c.link_hold_ns = b.watchdogs.host_hold_ns;
  c.link_stop_ns = b.watchdogs.host_stop_ns;
  c.goal_stale_ns = b.watchdogs.goal_stale_ns;
  c.overrun_limit = b.overrun.max_consecutive;
  // Setpoints come from generators that respect these limits exactly; allow rounding and the
  // finite-difference error of deriving joint rates from Cartesian setpoints through IK.
  c.tolerance = 0.05;
  return c;
}

bool fulcrum_wrist_from_tip(const PortConfig& port, const Eigen::Vector3d& tip_mm,
                            Eigen::Vector3d& wrist_mm) {
  const Eigen::Vector3d to_port = port.position_mm - tip_mm;
  const double d = to_port.norm();
  if (!(d > 1e-3) || !tip_mm.allFinite()) return false;
  wrist_mm = tip_mm + port.instrument_length_mm * to_port / d;
  return true;
}

bool fulcrum_tip_from_wrist(const PortConfig& port, const Eigen::Vector3d& wrist_mm,
                            Eigen::Vector3d& tip_mm) {
  const Eigen::Vector3d to_port = port.position_mm - wrist_mm;
  const double d = to_port.norm();
  if (!(d > 1e-3) || !wrist_mm.allFinite()) return false;
  tip_mm = wrist_mm + port.instrument_length_mm * to_port / d;
  return true;
}

bool JointController::apply(Event e) {
  const Transition t = transition(mode_, e);
  if (!t.allowed) return false;
  mode_ = t.next;
  return true;
}

Outcome JointController::refuse_if_latched() const {
  const std::uint32_t latched = supervisor_.active() & ~Supervisor::bit(FaultCode::kTargetInvalid);
  return latched != 0 ? Outcome{Reason::kFaultActive} : Outcome{};
}

bool JointController::tool_goal_from_tip(const Eigen::Vector3d& tip_mm,
                                         Eigen::Vector3d& tool_mm) const {
  if (!port_.enabled) {
    tool_mm = tip_mm;
    return true;
  }
  return fulcrum_wrist_from_tip(port_, tip_mm, tool_mm);
}

Outcome JointController::on_command(const protocol::Command& c, std::int64_t now_ns) {
  const Event e = event_of(c.code);
  const Transition t = transition(mode_, e);
  if (!t.allowed) return {t.refusal};
  switch (c.code) {
    case CommandCode::kStartup:
      bus_.enable();
      mode_ = t.next;
      return {};
    case CommandCode::kShutdown:
      if (t.next == Mode::kOff) {
        bus_.disable();
      } else {
        after_stop_ = AfterStop::kOff;
        brake();
      }
      mode_ = t.next;
      resume_on_valid_ = false;
      return {};
    case CommandCode::kStop:
      if (t.next == Mode::kStopping && mode_ != Mode::kStopping) {
        after_stop_ = AfterStop::kHold;
        brake();
      }
      mode_ = t.next;
      resume_on_valid_ = false;
      return {};
    case CommandCode::kFaultReset: {
      CycleInputs in;
      in.now_ns = now_ns;
      in.last_host_rx_ns = last_host_rx_ns_;
      in.host_link_matters = false;  // the reset itself arrived over the link
      in.target_valid = target_valid_;
      // Latched drive faults are reset at the drives too; those the drives need a few cycles to
      // clear (a CiA 402 fault reset) keep the reset refused until they are gone: the operator
      // repeats it (docs/buses.md, fault reset).
      bus_.reset_faults();
      in.bus_faults = bus_.fault_bits();
      if (supervisor_.reset(in) & ~Supervisor::bit(FaultCode::kTargetInvalid)) {
        return {Reason::kFaultActive};
      }
      mode_ = t.next;
      if (mode_ == Mode::kOff) bus_.disable();
      return {};
    }
    case CommandCode::kGetState:
      return {};
    case CommandCode::kSetPort:
      port_.enabled = true;
      port_.position_mm = {c.args[0], c.args[1], c.args[2]};
      if (c.arg_count == 4) port_.instrument_length_mm = c.args[3];
      return {};
    default:
      break;
  }
  if (auto r = refuse_if_latched(); !r.ok()) return r;
  switch (c.code) {
    case CommandCode::kHome:
      // Drives that home themselves (CiA 402 homing mode) do so first; the move to the board's
      // home pose follows when they report homing attained (step()).
      if (bus_.start_homing()) {
        bus_homing_ = true;
        homed_ = false;
      } else {
        start_joint_move(board_.home);
        homed_ = true;
      }
      break;
    case CommandCode::kWorkspaceView:
      start_joint_move(board_.view);
      break;
    case CommandCode::kMoveJoint: {
      if (c.arg_count != n_) return {Reason::kBadArguments};
      JointVector q = JointVector::Zero();
      for (std::size_t i = 0; i < n_; ++i) {
        const JointRange& r = board_.joints[i].range;
        if (c.args[i] < r.min || c.args[i] > r.max) return {Reason::kJointLimit};
        q[static_cast<Eigen::Index>(i)] = c.args[i];
      }
      const Eigen::Vector3d tool = kin_.forward(q).position_mm;
      if (!contains(board_.workspace, tool)) return {Reason::kOutsideWorkspace};
      start_joint_move(q);
      break;
    }
    case CommandCode::kMoveCartesian: {
      // Position of the tool point in the base frame. The motion is position-only: an
      // orientation (args 3–6) cannot be controlled (the 5-DOF arm cannot roll at all).
      if (c.arg_count == 7) return {Reason::kOrientationNotControllable};
      if (c.arg_count != 3) return {Reason::kBadArguments};
      const Eigen::Vector3d p{c.args[0], c.args[1], c.args[2]};
      if (!contains(board_.workspace, p)) return {Reason::kOutsideWorkspace};
      JointVector q;
      IkTarget ik;
      ik.position_mm = p;
      const IkResult res = kin_.inverse(ik, q_ref_, q);
      if (res.status != IkStatus::kOk && res.status != IkStatus::kNearSingular) {
        return {Reason::kJointLimit};
      }
      if (!start_cartesian_move(p, board_.path.v_max_mm_s)) return {Reason::kOutOfRange};
      break;
    }
    case CommandCode::kFollow:
      if (space_ == Space::kJoint) brake();
      supervisor_.forget_goal();
      have_goal_ = false;
      last_goal_ns_ = now_ns;
      if (space_ != Space::kJoint) start_cartesian_move(kin_.forward(q_ref_).position_mm, 0.0);
      break;
    default:
      return {Reason::kUnknownCommand};
  }
  mode_ = t.next;
  resume_on_valid_ = false;
  return {};
}

Outcome JointController::on_goal(const protocol::Goal& g, std::int64_t now_ns) {
  if (mode_ != Mode::kFollowing && !(mode_ == Mode::kHolding && resume_on_valid_)) {
    return {Reason::kIllegalInState};
  }
  if (g.frame != protocol::FrameId::kRobotBase) return {Reason::kUnknownFrame};
  if (have_goal_ && g.goal_id <= last_goal_id_) return {Reason::kStaleGoal};
  have_goal_ = true;
  last_goal_id_ = g.goal_id;
  last_goal_ns_ = now_ns;
  target_valid_ = g.target_valid;
  if (!g.target_valid) {
    // Marker lost: hold until a valid target comes back (following report §3.7.2).
    if (mode_ == Mode::kFollowing) {
      brake();
      apply(Event::kTargetLost);
      resume_on_valid_ = true;
    }
    return {};
  }
  // The motion is position-only: an orientation the host asks for would not be followed (the
  // 5-DOF arm cannot roll about the probe axis; 3-joint robots have no actuated orientation).
  if (g.has_orientation) return {Reason::kOrientationNotControllable};
  const Eigen::Vector3d tip{g.position_mm[0], g.position_mm[1], g.position_mm[2]};
  if (auto r = refuse_if_latched(); !r.ok()) return r;
  // The workspace bounds the tool point (the wrist, for a robot holding an instrument through
  // a port), so the goal is checked after projection through the port.
  Eigen::Vector3d tool;
  if (!tool_goal_from_tip(tip, tool)) return {Reason::kOutOfRange};
  const GoalCheck chk = supervisor_.check_goal(tool);
  if (!chk.ok()) return {chk.reason};  // a workspace fault reacts in the next step()
  JointVector q;
  IkTarget ik;
  ik.position_mm = tool;
  const IkResult res = kin_.inverse(ik, q_ref_, q);
  if (res.status == IkStatus::kUnreachable) return {Reason::kOutsideWorkspace};
  if (res.status != IkStatus::kOk && res.status != IkStatus::kNearSingular) {
    return {Reason::kJointLimit};
  }
  const double speed =
      g.speed_limit_mm_s > 0.F ? static_cast<double>(g.speed_limit_mm_s) : board_.path.v_max_mm_s;
  if (!start_cartesian_move(tool, std::min(speed, board_.path.v_max_mm_s))) {
    return {Reason::kOutOfRange};
  }
  if (mode_ == Mode::kHolding) {
    apply(Event::kTargetBack);
    resume_on_valid_ = false;
  }
  return {};
}

void JointController::step_bus_homing() {
  if (mode_ != Mode::kHoming) {  // stopped, faulted or held meanwhile: the drives stop homing
    bus_homing_ = false;
    return;
  }
  const int state = bus_.homing_state();
  if (state == 2) {  // homing attained: the drives' positions are referenced now
    bus_homing_ = false;
    sync_to_measured();
    start_joint_move(board_.home);
    homed_ = true;
  } else if (state < 0) {  // failed or timed out (the bus says why): idle, not homed
    bus_homing_ = false;
    sync_to_measured();
    apply(Event::kMotionDone);
  }
}

void JointController::on_session_opened(std::int64_t /*now_ns*/) {
  if (mode_ == Mode::kFollowing || mode_ == Mode::kMoving || mode_ == Mode::kHoming) {
    brake();
    mode_ = Mode::kHolding;
  }
  resume_on_valid_ = false;
  have_goal_ = false;
}

void JointController::react(const Verdict& v) {
  if (v.raised == 0) return;
  switch (strongest_reaction(v.raised)) {
    case Reaction::kDisable:
      bus_.disable();
      apply(Event::kFaultDisable);
      sync_to_measured();
      break;
    case Reaction::kControlledStop:
      after_stop_ = AfterStop::kFault;
      brake();
      apply(Event::kFaultStop);
      break;
    case Reaction::kHold:
      if (mode_ == Mode::kIdle || mode_ == Mode::kHolding || mode_ == Mode::kStopping ||
          mode_ == Mode::kOff || mode_ == Mode::kFault || mode_ == Mode::kEnabling) {
        apply(Event::kFaultHold);
        break;
      }
      brake();
      apply(Event::kFaultHold);
      if ((v.raised & Supervisor::bit(FaultCode::kWorkspace)) != 0 &&
          board_.workspace_reaction == WorkspaceReaction::kViewPose) {
        view_after_hold_ = true;  // the following report: stop, then return to the view pose
      }
      break;
    case Reaction::kNone:
      break;
  }
  resume_on_valid_ = resume_on_valid_ && mode_ == Mode::kHolding &&
                     (v.raised & ~Supervisor::bit(FaultCode::kTargetInvalid)) == 0;
}

void JointController::step(std::int64_t now_ns, double dt_s, std::int64_t last_host_rx_ns,
                           bool overrun, const ExternalInputs& ext) {
  now_ns_ = now_ns;
  last_host_rx_ns_ = last_host_rx_ns;
  verdict_ = Verdict{};
  bus_.read(std::span(feedback_.data(), n_));
  for (std::size_t i = 0; i < n_; ++i) {
    q_meas_[static_cast<Eigen::Index>(i)] = feedback_[i].position;
    qd_meas_[static_cast<Eigen::Index>(i)] = feedback_[i].velocity;
  }
  if (!(dt_s > 0.0)) return;

  if (mode_ == Mode::kEnabling && bus_.enabled()) {
    sync_to_measured();
    apply(Event::kEnabled);
  }
  if (bus_homing_) step_bus_homing();
  const bool powered = mode_ != Mode::kOff && mode_ != Mode::kFault && mode_ != Mode::kEnabling;
  // After a stall of the loop, position drives stood at the last setpoint: on an all-position
  // board the motion goes on from it by a bounded step. Velocity and torque drives kept moving
  // on the last command: the whole gap (kMaxStepPeriods).
  // dt_s > 0 here; beyond ~292 years it no longer fits in ns (and needs no precision).
  const std::int64_t dt_ns =
      dt_s < 9e9 ? std::llround(dt_s * 1e9) : std::int64_t{9'000'000'000'000'000'000};
  const std::int64_t step_ns = hold_on_stall_ ? bounded_step_ns(dt_ns, board_.period_ns) : dt_ns;
  if (step_ns < dt_ns) {
    ++late_steps_;
    late_time_ns_ += dt_ns - step_ns;
    dt_s = static_cast<double>(step_ns) * 1e-9;
  }
  if (powered && !bus_homing_) {
    run_motion(dt_s);
  } else {
    sync_to_measured();
  }

  CycleInputs in;
  in.now_ns = now_ns;
  in.last_host_rx_ns = last_host_rx_ns;
  in.last_goal_ns = last_goal_ns_;
  in.following = mode_ == Mode::kFollowing;
  // While the drives are powered the host must be alive: silent past the hold time the robot
  // holds, past the stop time it stops and the drives are disabled (idle included).
  in.host_link_matters = powered;
  in.target_valid = target_valid_;
  in.overrun = overrun;
  in.force_n = ext.force_n;
  in.force_valid = ext.force_valid;
  in.estop = ext.estop;
  in.bus_faults = powered ? bus_.fault_bits() : 0;
  in.bus_fault_joint = bus_.fault_joint();
  CycleMotion m;
  m.q_cmd = q_ref_;
  m.qd_cmd = qd_ref_;
  m.qdd_cmd = qdd_ref_;
  m.torque_cmd = effort_;
  m.q_meas = q_meas_;
  m.tool_cmd_mm = tool_ref_mm_;
  m.tool_vel_cmd_mm_s = tool_vel_ref_mm_s_;
  if (!powered) {
    // Nothing is commanded: only watchdogs and inputs apply.
    m.q_cmd = q_meas_;
    m.qd_cmd.setZero();
    m.qdd_cmd.setZero();
    m.torque_cmd.setZero();
    m.tool_cmd_mm = kin_.forward(q_meas_).position_mm;
    m.tool_vel_cmd_mm_s.setZero();
    if (!contains(board_.workspace, m.tool_cmd_mm)) m.tool_cmd_mm = tool_ref_mm_;
  }
  const Verdict v = supervisor_.check_cycle(in, m);
  if (verdict_.raised == 0) {  // keep the detail of a fault already raised in run_motion
    verdict_.first = v.first;
    verdict_.joint = v.joint;
    verdict_.value = v.value;
  }
  verdict_.raised |= v.raised;
  verdict_.worst = v.worst;
  react(v);

  // Completion events.
  if (motion_settled()) {
    if ((mode_ == Mode::kHoming && !bus_homing_) || mode_ == Mode::kMoving) {
      apply(Event::kMotionDone);
    }
    if (mode_ == Mode::kStopping) {
      switch (after_stop_) {
        case AfterStop::kHold:
          apply(Event::kStoppedHold);
          break;
        case AfterStop::kOff:
          apply(Event::kStoppedOff);
          bus_.disable();
          break;
        case AfterStop::kFault:
          apply(Event::kStoppedFault);
          bus_.disable();
          break;
      }
    }
    if (mode_ == Mode::kHolding && view_after_hold_) {
      view_after_hold_ = false;
      start_joint_move(board_.view);
      mode_ = Mode::kMoving;
    }
  }
  if (mode_ != Mode::kOff && mode_ != Mode::kFault && mode_ != Mode::kEnabling) {
    command_joints(dt_s);
  }
}

Eigen::Vector3d JointController::tip_mm() const {
  Eigen::Vector3d tool = kin_.forward(q_meas_).position_mm;
  if (!port_.enabled) return tool;
  Eigen::Vector3d tip;
  return fulcrum_tip_from_wrist(port_, tool, tip) ? tip : tool;
}

protocol::State JointController::state(std::int64_t now_ns) const {
  protocol::State s;
  s.time_ns = now_ns;
  s.last_goal_id = last_goal_id_;
  s.active_faults = supervisor_.active();
  s.mode = mode_;
  s.flags = static_cast<std::uint8_t>((homed_ ? protocol::state_flags::kHomed : 0) |
                                      (bus_.enabled() ? protocol::state_flags::kEnabled : 0) |
                                      (target_valid_ ? protocol::state_flags::kTargetValid : 0));
  s.n_joints = static_cast<std::uint8_t>(n_);
  const Eigen::Vector3d tip = tip_mm();
  const ToolPose pose = kin_.forward(q_meas_);
  for (int i = 0; i < 3; ++i)
    s.tip_position_mm[static_cast<std::size_t>(i)] = static_cast<float>(tip[i]);
  const Eigen::Quaterniond q = pose.orientation.normalized();
  s.tip_orientation_wxyz = {static_cast<float>(q.w()), static_cast<float>(q.x()),
                            static_cast<float>(q.y()), static_cast<float>(q.z())};
  for (std::size_t i = 0; i < n_; ++i) {
    s.joint_position[i] = static_cast<float>(q_meas_[static_cast<Eigen::Index>(i)]);
    s.joint_velocity[i] = static_cast<float>(qd_meas_[static_cast<Eigen::Index>(i)]);
  }
  return s;
}

}  // namespace sonoservo::fw
