#include "ctl_loop.hpp"

namespace sonoservo::fw {

using protocol::CommandCode;
using protocol::MsgType;

CtlLoop::CtlLoop(const protocol::Key& key, const CtlLoopConfig& cfg, protocol::RandomSource rng)
    : cfg_(cfg),
      link_(key, cfg.link, rng),
      ctl_(cfg.controller),
      state_every_ns_(cfg.state_hz > 0 ? static_cast<std::int64_t>(1e9 / cfg.state_hz)
                                       : std::int64_t{1} << 62) {}

bool CtlLoop::open(const protocol_io::Address& listen, std::string& error) {
  return link_.open(listen, error);
}

void CtlLoop::handle_commands(std::int64_t now_ns) {
  for (std::size_t i = 0; i < inbox_.n_commands; ++i) {
    const protocol::Command& c = inbox_.commands[i];
    const CommandOutcome out = ctl_.on_command(c, now_ns);
    if (out.ok()) {
      protocol::Ack a;
      a.request_id = c.request_id;
      a.ref_seq = inbox_.command_seq[i];
      a.ref_type = MsgType::kCommand;
      a.command = static_cast<std::uint8_t>(c.code);
      a.mode = ctl_.mode();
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
    }
  }
}

void CtlLoop::handle_goal(std::int64_t now_ns) {
  if (!inbox_.has_goal) return;
  const protocol::Reason r = ctl_.on_goal(inbox_.goal, now_ns);
  if (r == protocol::Reason::kNone) return;
  protocol::Nack n;
  n.request_id = inbox_.goal.goal_id;
  n.ref_seq = inbox_.goal_seq;
  n.ref_session = link_.endpoint().session_id();
  n.ref_type = static_cast<std::uint8_t>(MsgType::kGoal);
  n.reason = r;
  link_.send(n, now_ns);
}

void CtlLoop::report_faults(std::int64_t now_ns) {
  const std::uint32_t faults = ctl_.faults();
  if (faults == reported_faults_) return;
  for (std::uint8_t bit = 0; bit < protocol::kFaultCodeCount; ++bit) {
    const std::uint32_t m = 1U << bit;
    if (((faults ^ reported_faults_) & m) == 0) continue;
    protocol::FaultEvent e;
    e.time_ns = now_ns;
    e.active_faults = faults;
    e.code = static_cast<protocol::FaultCode>(bit);
    e.raised = (faults & m) != 0;
    // The stand-in controller's reactions: a dead link stops and disables, the rest hold.
    e.reaction = e.code == protocol::FaultCode::kLinkDead ? protocol::Reaction::kDisable
                                                          : protocol::Reaction::kHold;
    link_.send(e, now_ns);
  }
  reported_faults_ = faults;
}

void CtlLoop::cycle(std::int64_t now_ns, bool overrun) {
  if (!started_) {
    started_ = true;
    prev_ns_ = now_ns - cfg_.period_ns;
    next_state_ns_ = now_ns;
    next_roll_ns_ = now_ns + 1'000'000'000;
  }
  stats_.add(now_ns - prev_ns_, overrun);
  const double dt_s = static_cast<double>(now_ns - prev_ns_) * 1e-9;
  prev_ns_ = now_ns;

  inbox_.clear();
  link_.receive(now_ns, inbox_, cfg_.max_frames_per_cycle);
  if (inbox_.session_opened) ctl_.on_session_opened();
  handle_commands(now_ns);
  handle_goal(now_ns);
  ctl_.step(now_ns, dt_s, link_.endpoint().last_rx_ns());
  link_.endpoint().set_status(static_cast<std::uint8_t>(ctl_.mode()));
  report_faults(now_ns);
  if (now_ns >= next_state_ns_) {
    protocol::State s = ctl_.state(now_ns);
    s.loop = stats_.snapshot();
    link_.send(s, now_ns);
    next_state_ns_ = now_ns + state_every_ns_;
  }
  link_.tick(now_ns);
  if (now_ns >= next_roll_ns_) {
    stats_.roll_window();
    next_roll_ns_ = now_ns + 1'000'000'000;
  }
}

}  // namespace sonoservo::fw
