// `sonoservo demo`: the embedded default run. Starts sonoservo-ctl as a child process with a
// fresh key, opens an authenticated session over loopback UDP, and drives the controller's
// simulated robot through a scripted sequence of targets, a marker-lost episode and an
// out-of-workspace goal, printing progress and final errors.
#pragma once

#include <string>
#include <vector>

namespace sonoservo::host {

struct DemoOptions {
  std::string ctl_path;      ///< sonoservo-ctl executable ("" = next to this program)
  double dwell_s = 1.5;      ///< time per target [s]
  double goal_rate_hz = 25;  ///< GOAL stream rate (the scanner's volume rate) [Hz]
  bool quiet = false;
  /// Extra arguments for sonoservo-ctl, e.g. {"--bus", "canopen", "--can", "slcan:/tmp/tty"}
  /// to run the demo against simulated drives in another process (integration tests).
  std::vector<std::string> ctl_args;
};

int run_demo(const DemoOptions& opt);

}  // namespace sonoservo::host
