#include "ctl_loop.hpp"

#include "rt/loop_clock.hpp"

#include <algorithm>

namespace sonoservo::fw {

using protocol::CommandCode;
using protocol::MsgType;

namespace {
/// How long after start-up a configured force source may be without a valid reading [ns].
constexpr std::int64_t kInputsGraceNs = 1'000'000'000;

protocol::EndpointConfig link_config(const protocol::EndpointConfig& base, const Board& b) {
  protocol::EndpointConfig c = base;
  c.n_joints = static_cast<std::uint8_t>(b.n_joints);
  c.board_id = b.id;
  return c;
}
}  // namespace

CtlLoop::CtlLoop(const protocol::Key& key, const Board& board, const CtlLoopConfig& cfg,
                 protocol::RandomSource rng)
    : link_(key, link_config(cfg.link, board), rng, cfg.link_options),
      board_(board),
      state_every_ns_(cfg.state_hz > 0 ? static_cast<std::int64_t>(1e9 / cfg.state_hz)
                                       : std::int64_t{1} << 62),
      cfg_(cfg) {
  KinematicsConfigError kerr = KinematicsConfigError::kNone;
  const Kinematics* kin = make_kinematics(board_.kinematics, kin_storage_, {}, &kerr);
  if (kin == nullptr) {
    error_ = "board '" + std::string(board_.name.view()) + "': kinematics configuration invalid (" +
             std::to_string(static_cast<int>(kerr)) + ")";
    return;
  }
  if (!bus_stack_.build(board_, board_.home, cfg.bus, error_)) return;
  controller_ = std::make_unique<JointController>(board_, *kin, bus_stack_.bus());
  if (bus_stack_.sim() != nullptr) controller_->bound_every_step();
}

bool CtlLoop::open(const protocol_io::Address& listen, std::string& error) {
  return link_.open(listen, error);
}

void CtlLoop::handle_commands(std::int64_t now_ns) {
  for (std::size_t i = 0; i < inbox_.n_commands; ++i) {
    const protocol::Command& c = inbox_.commands[i];
    const Outcome out = controller_->on_command(c, now_ns);
    if (out.ok()) {
      log(telemetry::event::command_accepted(now_ns, c.code, c.request_id, controller_->mode()));
      protocol::Ack a;
      a.request_id = c.request_id;
      a.ref_seq = inbox_.command_seq[i];
      a.ref_type = MsgType::kCommand;
      a.command = static_cast<std::uint8_t>(c.code);
      a.mode = controller_->mode();
      link_.send(a, now_ns);
      if (c.code == CommandCode::kGetState) next_state_ns_ = now_ns;
    } else {
      protocol::Nack n;
      n.request_id = c.request_id;
      n.ref_seq = inbox_.command_seq[i];
      n.ref_session = link_.endpoint().session_id();
      n.ref_type = static_cast<std::uint8_t>(MsgType::kCommand);
      n.command = static_cast<std::uint8_t>(c.code);
      n.reason = out.reason;
      link_.send(n, now_ns);
      log(telemetry::event::command_refused(now_ns, c.code, c.request_id, out.reason));
    }
  }
}

void CtlLoop::handle_goal(std::int64_t now_ns) {
  if (!inbox_.has_goal) return;
  const Outcome out = controller_->on_goal(inbox_.goal, now_ns);
  if (out.ok()) return;
  protocol::Nack n;
  n.request_id = inbox_.goal.goal_id;
  n.ref_seq = inbox_.goal_seq;
  n.ref_session = link_.endpoint().session_id();
  n.ref_type = static_cast<std::uint8_t>(MsgType::kGoal);
  n.reason = out.reason;
  link_.send(n, now_ns);
  log(telemetry::event::goal_refused(now_ns, inbox_.goal.goal_id, out.reason));
}

void CtlLoop::report_faults(std::int64_t now_ns) {
  const std::uint32_t faults = controller_->faults();
  if (faults == reported_faults_) return;
  for (std::uint8_t bit = 0; bit < protocol::kFaultCodeCount; ++bit) {
    const std::uint32_t m = 1U << bit;
    if (((faults ^ reported_faults_) & m) == 0) continue;
    protocol::FaultEvent e;
    e.time_ns = now_ns;
    e.active_faults = faults;
    e.code = static_cast<protocol::FaultCode>(bit);
    e.raised = (faults & m) != 0;
    e.reaction = reaction_of(e.code);
    const Verdict& v = controller_->last_verdict();
    if (e.raised && (v.raised & m) != 0 && v.first == e.code) {
      e.value = static_cast<float>(v.value);
      e.joint = v.joint;
    }
    link_.send(e, now_ns);
    if (e.raised) {
      log(telemetry::event::fault_raised(now_ns, e.code, e.reaction, e.value,
                                         e.joint == 0xFF ? -1 : e.joint, faults));
      if (is_bus_fault(e.code)) note_bus_fault(now_ns);
    } else {
      log(telemetry::event::fault_cleared(now_ns, e.code, faults));
    }
  }
  reported_faults_ = faults;
}

bool CtlLoop::is_bus_fault(protocol::FaultCode c) {
  using protocol::FaultCode;
  return c == FaultCode::kDriveHeartbeat || c == FaultCode::kDriveEmergency ||
         c == FaultCode::kDriveFault || c == FaultCode::kBusError;
}

void CtlLoop::note_bus_fault(std::int64_t now_ns) {
  if (tel_ == nullptr) return;
  const std::string_view text = bus_stack_.bus().fault_message();
  if (text.empty()) return;
  telemetry::TextNote n;
  n.time_ns = now_ns;
  n.severity = telemetry::Severity::kError;
  n.size = static_cast<std::uint8_t>(std::min(text.size(), n.text.size()));
  std::copy_n(text.data(), n.size, n.text.data());
  tel_->note(n);
}

void CtlLoop::attach_telemetry(telemetry::TelemetryWriter& writer, double sample_hz) {
  tel_ = &writer;
  decimator_ = telemetry::Decimator(sample_hz, board_.period_ns);
}

bool CtlLoop::open_sim_truth(const std::string& path, std::string& error) {
  if (bus_stack_.sim() == nullptr) {
    error = "--sim-truth needs the simulated joints (--bus sim or a board with bus: sim), not ";
    error.append(bus_stack_.description());
    return false;
  }
  return truth_.open(path, board_.id, error);
}

void CtlLoop::publish_truth(std::int64_t now_ns) {
  const SimJoints& plant = bus_stack_.sim()->plant();
  protocol_io::SimTruthSample s;
  // Each cycle advances the plant by the time since the previous one, starting one period
  // ahead, so after advance() it stands at the cycle's time plus one period.
  s.time_ns = now_ns + board_.period_ns;
  s.cycle = cycle_index_;
  const std::size_t n = std::min(plant.n_joints(), protocol_io::kSimTruthMaxJoints);
  s.n_joints = static_cast<std::uint32_t>(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.position[i] = plant.true_position(i);
    s.velocity[i] = plant.true_velocity(i);
  }
  truth_.publish(s);
}

void CtlLoop::emit_sample(std::int64_t now_ns, bool overrun, std::int64_t wake_latency_ns) {
  telemetry::CycleSample s;
  s.time_ns = now_ns;
  s.cycle = cycle_index_;
  s.wake_latency_ns = wake_latency_ns;
  s.faults = controller_->faults();
  s.mode = controller_->mode();
  s.n_joints = static_cast<std::uint8_t>(board_.n_joints);
  s.overrun = overrun;
  telemetry::copy_joints(s.q, controller_->q_measured().data(), board_.n_joints);
  telemetry::copy_joints(s.q_ref, controller_->q_reference().data(), board_.n_joints);
  const Eigen::Vector3d tip = controller_->tip_mm();
  s.tool_mm = {tip.x(), tip.y(), tip.z()};
  s.last_goal_id = controller_->last_goal_id();
  s.compute_ns = LoopClock::now_ns() - now_ns;
  tel_->push_sample(s);
}

ExternalInputs CtlLoop::poll_inputs(std::int64_t now_ns) {
  ExternalInputs ext;
  inputs_.poll(now_ns);
  const inputs::InputSample& s = inputs_.sample();
  ext.estop = s.estop;  // already asserted when an e-stop source is lost or unknown
  if (s.has_force) {
    ext.force_n = s.force_peak_n;
    // A force source needs a moment after start-up for its first record (and its tare).
    ext.force_valid = s.force_valid || now_ns < inputs_grace_until_ns_;
  }
  return ext;
}

void CtlLoop::cycle(std::int64_t now_ns, bool overrun, std::int64_t wake_latency_ns) {
  if (!started_) {
    started_ = true;
    prev_ns_ = now_ns - board_.period_ns;
    next_state_ns_ = now_ns;
    next_roll_ns_ = now_ns + 1'000'000'000;
    next_counters_ns_ = now_ns + 60'000'000'000;
    inputs_grace_until_ns_ = now_ns + kInputsGraceNs;
  }
  stats_.add(now_ns - prev_ns_, overrun);
  const std::int64_t dt_ns = now_ns - prev_ns_;
  const double dt_s = static_cast<double>(dt_ns) * 1e-9;
  prev_ns_ = now_ns;

  ++cycle_index_;
  if (overrun) {
    ++consecutive_overruns_;
    ++total_overruns_;
    log(telemetry::event::overrun(now_ns, wake_latency_ns, consecutive_overruns_, total_overruns_));
  } else {
    consecutive_overruns_ = 0;
  }
  const protocol::Mode mode_before = controller_->mode();

  inbox_.clear();
  link_.receive(now_ns, inbox_, cfg_.max_frames_per_cycle);
  if (inbox_.session_opened) {
    controller_->on_session_opened(now_ns);
    log(telemetry::event::session_opened(now_ns, link_.endpoint().session_id()));
  }
  handle_commands(now_ns);
  handle_goal(now_ns);
  JointBus& bus = bus_stack_.bus();
  bus.begin_cycle(now_ns);
  controller_->step(now_ns, dt_s, link_.endpoint().last_rx_ns(), overrun, poll_inputs(now_ns));
  bus.end_cycle(now_ns);
  // The simulated plant moves by the controller's step (a real bus's drives move by
  // themselves): at most JointController::kMaxStepPeriods periods, so a stall of this computer
  // stretches the simulated world's time instead of moving the robot on a stale command.
  bus.advance(JointController::bounded_step_ns(dt_ns, board_.period_ns));
  if (truth_.is_open()) publish_truth(now_ns);
  link_.endpoint().set_status(static_cast<std::uint8_t>(controller_->mode()));
  report_faults(now_ns);
  if (now_ns >= next_state_ns_) {
    protocol::State s = controller_->state(now_ns);
    s.loop = stats_.snapshot();
    link_.send(s, now_ns);
    next_state_ns_ = now_ns + state_every_ns_;
  }
  link_.tick(now_ns);
  if (now_ns >= next_roll_ns_) {
    stats_.roll_window();
    next_roll_ns_ = now_ns + 1'000'000'000;
  }
  if (tel_ == nullptr) return;
  if (controller_->mode() != mode_before)
    log(telemetry::event::mode_change(now_ns, mode_before, controller_->mode()));
  if (now_ns >= next_counters_ns_) {
    const auto& c = link_.endpoint().counters();
    log(telemetry::event::link_counters(now_ns, c.rx_accepted, c.rx_bad_mac, c.rx_replay,
                                        c.rx_no_session, c.rx_malformed()));
    next_counters_ns_ = now_ns + 60'000'000'000;
  }
  if (decimator_.tick()) emit_sample(now_ns, overrun, wake_latency_ns);
}

}  // namespace sonoservo::fw
