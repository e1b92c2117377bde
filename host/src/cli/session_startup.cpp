#include "cli/session_startup.hpp"

#include "sonoservo/protocol/describe.hpp"

namespace sonoservo::host {

namespace {

using protocol::CommandCode;
using protocol::Mode;
using protocol::Reason;

bool command(SessionClient& s, CommandCode c, const char* what, std::string& error) {
  const auto r = s.command(c);
  if (r == Reason::kNone) return true;
  error = std::string(what) + " refused";
  if (!r.has_value()) {
    error.append(" (no answer)");
  } else {
    error.append(": ").append(protocol::explain(*r));
  }
  return false;
}

bool idle_homed(const SessionClient& s) {
  return s.state.mode == Mode::kIdle && (s.state.flags & protocol::state_flags::kHomed) != 0;
}

}  // namespace

bool bring_up(SessionClient& s, const BringUpOptions& opt, std::string& error) {
  if (!opt.no_start) {
    // A previous host's stop or shutdown may still be running: let it finish first.
    s.wait_for([&s] { return s.state.mode != Mode::kStopping && s.state.mode != Mode::kEnabling; },
               5.0);
    if (s.state.mode == Mode::kFault) {
      error = "the controller is in fault (" + std::to_string(s.state.active_faults) +
              "): reset it first (sonoservo console)";
      return false;
    }
    if (s.state.mode == Mode::kFollowing || s.state.mode == Mode::kHolding ||
        s.state.mode == Mode::kMoving) {
      if (!command(s, CommandCode::kStop, "stop", error)) return false;
      s.wait_for([&s] { return s.state.mode == Mode::kIdle || s.state.mode == Mode::kHolding; },
                 5.0);
    }
    if (s.state.mode == Mode::kOff && !command(s, CommandCode::kStartup, "startup", error)) {
      return false;
    }
    if (!s.wait_for([&s] { return s.state.mode == Mode::kIdle; }, 3.0)) {
      error = "the robot was not enabled";
      return false;
    }
    if (!command(s, CommandCode::kHome, "home", error)) return false;
    if (!s.wait_for([&s] { return idle_homed(s) && s.state.mode == Mode::kIdle; },
                    opt.home_timeout_s)) {
      error = "the robot did not reach home";
      return false;
    }
    if (opt.workspace_view) {
      if (!command(s, CommandCode::kWorkspaceView, "workspace view", error)) return false;
      // Leaves idle while it moves, and comes back to idle at the view pose.
      s.wait_for([&s] { return s.state.mode != Mode::kIdle; }, 1.0);
      if (!s.wait_for([&s] { return s.state.mode == Mode::kIdle; }, opt.home_timeout_s)) {
        error = "the robot did not reach the workspace view pose";
        return false;
      }
    }
  }
  if (s.state.mode != Mode::kFollowing) {
    return command(s, CommandCode::kFollow, "follow", error);
  }
  return true;
}

}  // namespace sonoservo::host
