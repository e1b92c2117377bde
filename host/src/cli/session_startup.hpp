// Bringing a controller from whatever state a previous host left it in to following, for the
// streaming hosts (`track live`, `track follow`): let a running stop or start-up finish, stop
// motion, refuse a faulted controller (the operator resets it), start up, home, optionally move
// to the workspace view pose, and enter following. Each wait is bounded.
#pragma once

#include <string>

#include "cli/session_client.hpp"

namespace sonoservo::host {

struct BringUpOptions {
  bool no_start = false;        ///< the robot is already enabled and homed: only enter following
  bool workspace_view = false;  ///< move to the board's view pose before following
  double home_timeout_s = 15.0;
};

/// True when the controller is following; false with a sentence (refused command, fault,
/// timeout).
bool bring_up(SessionClient& s, const BringUpOptions& opt, std::string& error);

}  // namespace sonoservo::host
