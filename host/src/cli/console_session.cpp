#include "cli/console_session.hpp"

#include <csignal>
#include <cstdio>

#include "sonoservo/protocol/describe.hpp"

namespace sonoservo::host {

using protocol::CommandCode;
using protocol::Mode;
using protocol::Reason;

namespace {

bool in_motion(Mode m) {
  return m == Mode::kHoming || m == Mode::kMoving || m == Mode::kStopping || m == Mode::kEnabling;
}

double since_s(std::int64_t t0_ns) {
  return static_cast<double>(session_now_ns() - t0_ns) / 1e9;
}

}  // namespace

Console::Console(HostLink& link, SessionClient& session, Terminal* keys, bool interactive,
                 const ConsoleTimings& t)
    : link_(link), s_(session), keys_(keys), interactive_(interactive), t_(t) {}

bool Console::link_ok() const {
  const auto& ep = link_.endpoint();
  return ep.established() &&
         ep.link_up(session_now_ns(), static_cast<std::int64_t>(t_.link_lost_s * 1e9));
}

void Console::pump() {
  s_.pump();
  for (const auto& f : s_.faults) std::printf("%s\n", fault_event_sentence(f).c_str());
  s_.faults.clear();
  const bool up = link_ok();
  if (was_up_ && !up) {
    std::fprintf(stderr,
                 "connection lost: no authentic frame from the controller for %.1f s (its host "
                 "watchdogs hold, then stop the robot); reconnecting\n",
                 t_.link_lost_s);
  } else if (!was_up_ && up && s_.states > 0) {
    std::printf("connected: %s\n", mode_line().c_str());
  }
  was_up_ = up;
  std::fflush(stdout);
}

void Console::idle(int timeout_ms) {
  pump();
  if (timeout_ms > 0) link_.wait(timeout_ms);
  pump();
}

bool Console::connect(double timeout_s) {
  const std::int64_t t0 = session_now_ns();
  while (since_s(t0) < timeout_s && !interrupted()) {
    s_.pump();
    if (link_.endpoint().established() && s_.states > 0) {
      pump();
      return true;
    }
    link_.wait(5);
  }
  return false;
}

std::optional<Reason> Console::send(CommandCode code, std::span<const float> args) {
  const auto r = s_.command(code, args);
  pump();
  return r;
}

bool Console::command_ok(CommandCode code, std::span<const float> args) {
  const auto r = send(code, args);
  if (!r) {
    std::fprintf(stderr, "failed: the controller did not answer %s within 1 s%s\n",
                 protocol::to_string(code), link_ok() ? "" : " (connection lost)");
    return false;
  }
  if (*r != Reason::kNone) {
    std::fprintf(stderr, "%s\n", refusal_sentence(*r).c_str());
    return false;
  }
  return true;
}

bool Console::wait_state(const std::function<bool()>& pred, double timeout_s) {
  const std::int64_t t0 = session_now_ns();
  for (;;) {
    pump();
    if (pred()) return true;
    if (since_s(t0) >= timeout_s) return false;
    link_.wait(5);
  }
}

bool Console::fresh_state() {
  const std::uint64_t n = s_.states;
  if (!command_ok(CommandCode::kGetState)) return false;
  return wait_state([this, n] { return s_.states > n; }, 0.5);
}

std::string Console::mode_line() const {
  const auto& st = s_.state;
  std::string s = "mode ";
  s.append(protocol::to_string(st.mode));
  s.append((st.flags & protocol::state_flags::kHomed) != 0 ? ", homed" : ", not homed");
  s.append((st.flags & protocol::state_flags::kEnabled) != 0 ? ", drives enabled"
                                                             : ", drives disabled");
  s.append(", faults: ").append(fault_list(st.active_faults));
  return s;
}

bool Console::stop_now(const char* why) {
  std::printf("%s: sending STOP\n", why);
  const std::uint64_t n = s_.states;
  const bool sent = command_ok(CommandCode::kStop);
  wait_state([this, n] { return s_.states > n && !in_motion(s_.state.mode); }, 3.0);
  const auto& p = s_.state.tip_position_mm;
  std::printf("stopped: %s; tip at (%.3f, %.3f, %.3f) mm\n", mode_line().c_str(),
              static_cast<double>(p[0]), static_cast<double>(p[1]), static_cast<double>(p[2]));
  return sent;
}

Console::Motion Console::wait_motion(const char* what, bool announce) {
  KeyScope keys(keys_ != nullptr && keys_->is_tty() ? keys_ : nullptr);
  if (announce && keys_ != nullptr && keys_->is_tty()) {
    std::printf("%s: moving; press any key to stop\n", what);
    std::fflush(stdout);
  }
  const std::uint64_t n0 = s_.states;
  const std::int64_t t0 = session_now_ns();
  while (since_s(t0) < t_.motion_timeout_s) {
    pump();
    if (!link_ok()) return Motion::kLinkLost;
    const bool key = keys_ != nullptr ? keys_->key_pressed() : interrupted();
    if (key) {
      stop_now(interrupted() ? "interrupted" : "key pressed");
      return Motion::kStopped;
    }
    if (s_.states > n0 && !in_motion(s_.state.mode)) {
      return s_.state.mode == Mode::kIdle && s_.state.active_faults == 0 ? Motion::kDone
                                                                         : Motion::kEnded;
    }
    link_.wait(5);
  }
  std::fprintf(stderr, "%s: not done within %.0f s\n", what, t_.motion_timeout_s);
  stop_now("timeout");
  return Motion::kTimeout;
}

Outcome Console::motion(CommandCode code, std::span<const float> args, const char* what) {
  if (!command_ok(code, args)) return link_ok() ? Outcome::kFailed : Outcome::kLinkLost;
  Motion m = wait_motion(what, true);
  if (m == Motion::kDone) {
    KeyScope keys(keys_ != nullptr && keys_->is_tty() ? keys_ : nullptr);
    if (!settle()) {
      stop_now("key pressed");
      m = Motion::kStopped;
    }
  }
  const auto& p = s_.state.tip_position_mm;
  switch (m) {
    case Motion::kDone:
      std::printf("%s: done; tip at (%.3f, %.3f, %.3f) mm\n", what, static_cast<double>(p[0]),
                  static_cast<double>(p[1]), static_cast<double>(p[2]));
      return Outcome::kOk;
    case Motion::kStopped:
      if (last_signal() == SIGINT) clear_interrupt();  // Ctrl-C during motion: stop only
      std::fprintf(stderr, "%s: stopped by the operator before it finished\n", what);
      return Outcome::kFailed;
    case Motion::kEnded:
      std::fprintf(stderr, "%s: the motion ended early: %s\n", what, mode_line().c_str());
      return Outcome::kFailed;
    case Motion::kTimeout:
      return Outcome::kFailed;
    case Motion::kLinkLost:
      return Outcome::kLinkLost;
  }
  return Outcome::kFailed;
}

Outcome Console::follow() {
  if (!command_ok(CommandCode::kFollow)) return Outcome::kFailed;
  std::printf(
      "follow: the controller now tracks streamed GOALs (robot base frame). This console does "
      "not stream goals: they come from the tracker (`sonoservo track`), which opens its own "
      "session with the same key. Without fresh goals the controller holds.\n");
  if (!interactive_ || keys_ == nullptr || !keys_->is_tty()) return Outcome::kOk;
  KeyScope keys(keys_);
  std::printf("following; press any key to stop and return to the menu\n");
  std::fflush(stdout);
  Mode last = s_.state.mode;
  for (;;) {
    pump();
    if (!link_ok()) return Outcome::kLinkLost;
    if (keys_->key_pressed()) {
      if (last_signal() == SIGINT) clear_interrupt();
      stop_now("key pressed");
      return Outcome::kOk;
    }
    const Mode m = s_.state.mode;
    if (m != last) {
      std::printf("mode %s\n", protocol::to_string(m));
      last = m;
    }
    if (m != Mode::kFollowing && m != Mode::kHolding) {
      std::fprintf(stderr, "follow ended: %s\n", mode_line().c_str());
      return Outcome::kFailed;
    }
    link_.wait(10);
  }
}

Outcome Console::fault_reset() {
  // A drive may need a few cycles to leave its fault state (CiA 402 fault reset): repeat while
  // the controller answers FAULT_ACTIVE, up to the reset window.
  const std::int64_t t0 = session_now_ns();
  int tries = 0;
  std::optional<Reason> r;
  for (;;) {
    r = send(CommandCode::kFaultReset);
    ++tries;
    if (!r || *r != Reason::kFaultActive || since_s(t0) >= t_.reset_window_s) break;
    wait_state([] { return false; }, 0.02);
  }
  if (!r) {
    std::fprintf(stderr, "failed: the controller did not answer fault-reset within 1 s\n");
    return link_ok() ? Outcome::kFailed : Outcome::kLinkLost;
  }
  if (*r != Reason::kNone) {
    std::fprintf(stderr, "%s", refusal_sentence(*r).c_str());
    if (*r == Reason::kFaultActive) {
      std::fprintf(stderr, " (still active after %d tries in %.1f s: %s)", tries, t_.reset_window_s,
                   fault_list(s_.state.active_faults).c_str());
    }
    std::fprintf(stderr, "\n");
    return Outcome::kFailed;
  }
  fresh_state();
  std::printf("fault reset: done after %d %s; %s\n", tries, tries == 1 ? "try" : "tries",
              mode_line().c_str());
  return Outcome::kOk;
}

void Console::print_position() {
  const auto& st = s_.state;
  const auto& p = st.tip_position_mm;
  const auto& q = st.tip_orientation_wxyz;
  std::printf("tip position: x %.3f  y %.3f  z %.3f mm (robot base frame)\n",
              static_cast<double>(p[0]), static_cast<double>(p[1]), static_cast<double>(p[2]));
  std::printf("orientation: quaternion w %.4f  x %.4f  y %.4f  z %.4f\n", static_cast<double>(q[0]),
              static_cast<double>(q[1]), static_cast<double>(q[2]), static_cast<double>(q[3]));
  std::printf("joints [mm or rad]:");
  for (std::size_t i = 0; i < st.n_joints && i < st.joint_position.size(); ++i) {
    std::printf("  q%zu %.4f", i + 1, static_cast<double>(st.joint_position[i]));
  }
  std::printf("\n%s\n", mode_line().c_str());
}

void Console::print_status() {
  const auto& st = s_.state;
  const auto& ep = link_.endpoint();
  const auto& c = ep.counters();
  std::printf("status: %s\n", mode_line().c_str());
  std::printf("  real-time loop: %s\n",
              (st.flags & protocol::state_flags::kRealTime) != 0 ? "yes (SCHED_FIFO)" : "no");
  if (st.loop.period_max_ns == 0) {
    std::printf(
        "  control loop: %llu cycles, %u overruns; period statistics after the first "
        "statistics window\n",
        static_cast<unsigned long long>(st.loop.cycles), st.loop.overruns);
  } else {
    std::printf(
        "  control loop: period p50 %.1f us, p99 %.1f us, max %.1f us; %u overruns in %llu "
        "cycles\n",
        st.loop.period_p50_ns / 1e3, st.loop.period_p99_ns / 1e3, st.loop.period_max_ns / 1e3,
        st.loop.overruns, static_cast<unsigned long long>(st.loop.cycles));
  }
  if (ep.rtt_ns() >= 0) {
    std::printf("  link: up, round trip %.1f us", static_cast<double>(ep.rtt_ns()) / 1e3);
  } else {
    std::printf("  link: %s, round trip not measured yet", link_ok() ? "up" : "down");
  }
  std::printf("; %llu frames sent, %llu accepted, %llu refused; %llu STATE frames\n",
              static_cast<unsigned long long>(c.tx_frames),
              static_cast<unsigned long long>(c.rx_accepted),
              static_cast<unsigned long long>(c.rx_frames - c.rx_accepted),
              static_cast<unsigned long long>(s_.states));
}

Outcome Console::run(const ConsoleCommand& c) {
  const std::span<const float> args(c.args);
  switch (c.action) {
    case Action::kQuit:
      return Outcome::kQuit;
    case Action::kHelp:
      std::printf("%s", menu_text().c_str());
      return Outcome::kOk;
    case Action::kStartup: {
      if (!command_ok(CommandCode::kStartup)) return Outcome::kFailed;
      const std::uint64_t n = s_.states;
      if (!wait_state([this, n] { return s_.states > n && s_.state.mode != Mode::kEnabling; },
                      t_.enable_timeout_s) ||
          s_.state.mode != Mode::kIdle) {
        std::fprintf(stderr, "startup: the drives did not enable: %s\n", mode_line().c_str());
        return Outcome::kFailed;
      }
      std::printf("startup: drives enabled; %s\n", mode_line().c_str());
      return Outcome::kOk;
    }
    case Action::kShutdown: {
      if (!command_ok(CommandCode::kShutdown)) return Outcome::kFailed;
      const std::uint64_t n = s_.states;
      if (!wait_state([this, n] { return s_.states > n && s_.state.mode == Mode::kOff; },
                      t_.enable_timeout_s)) {
        std::fprintf(stderr, "shutdown: the robot did not come to off: %s\n", mode_line().c_str());
        return Outcome::kFailed;
      }
      std::printf("shutdown: drives disabled; %s\n", mode_line().c_str());
      return Outcome::kOk;
    }
    case Action::kHome:
      return motion(CommandCode::kHome, {}, "home");
    case Action::kWorkspaceView:
      return motion(CommandCode::kWorkspaceView, {}, "workspace view");
    case Action::kMoveCartesian:
      return motion(CommandCode::kMoveCartesian, args, "move");
    case Action::kMoveJoint:
      if (s_.state.n_joints > 0 && args.size() != s_.state.n_joints) {
        std::fprintf(stderr, "joints: this robot has %u joints; give %u values\n",
                     static_cast<unsigned>(s_.state.n_joints),
                     static_cast<unsigned>(s_.state.n_joints));
        return Outcome::kFailed;
      }
      return motion(CommandCode::kMoveJoint, args, "joints");
    case Action::kFollow:
      return follow();
    case Action::kStop:
      return stop_now("stop") ? Outcome::kOk : Outcome::kFailed;
    case Action::kGetPosition:
      if (!fresh_state()) return Outcome::kFailed;
      print_position();
      return Outcome::kOk;
    case Action::kSetPort: {
      if (!command_ok(CommandCode::kSetPort, args)) return Outcome::kFailed;
      std::printf("port set at (%.3f, %.3f, %.3f) mm", static_cast<double>(args[0]),
                  static_cast<double>(args[1]), static_cast<double>(args[2]));
      if (args.size() == 4)
        std::printf(", instrument length %.3f mm", static_cast<double>(args[3]));
      std::printf("; goals are now projected through it\n");
      return Outcome::kOk;
    }
    case Action::kFaultReset:
      return fault_reset();
    case Action::kAccuracyTest:
      return accuracy(c);
    case Action::kWait: {
      const std::int64_t t0 = session_now_ns();
      while (since_s(t0) < static_cast<double>(args[0]) && !interrupted() && link_ok()) idle(10);
      if (!link_ok()) return Outcome::kLinkLost;
      std::printf("waited %.1f s: %s\n", static_cast<double>(args[0]), mode_line().c_str());
      return Outcome::kOk;
    }
    case Action::kStatus:
      fresh_state();
      print_status();
      return Outcome::kOk;
  }
  return Outcome::kFailed;
}

}  // namespace sonoservo::host
