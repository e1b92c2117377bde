// `sonoservo experiment NAME --real-time`: the servoing paper's experiments in wall-clock time
// across the real processes (docs/experiments.md, "Real time"). Each run starts
// `sonoservo sim world` (the real controller `sonoservo-ctl` on the simulated robot, the
// simulated scanner over OpenIGTLink, the truth per volume in a CSV) and the tracker
// (`sonoservo track live`, or `sonoservo track follow` for probe following) as child
// processes on loopback, waits for them with bounded timeouts, stops them, and computes the
// lock-step experiments' statistics (world::hold_stats, world::Traverse, world::PortRun,
// world::FollowingResult) from their logs: the TRUE tip from sim world's truth log, the
// tracked tip from the tracker's log, joined by each volume's timestamp.
// Starting, waiting for and stopping the processes, and reading their logs:
// experiment_realtime_run.hpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "world/experiments.hpp"
#include "world/following.hpp"

namespace sonoservo::host {

struct RealtimeOptions {
  std::string board;      ///< the port robot's board file (sim world's and the controller's)
  std::string arm_board;  ///< following: the 5-DOF arm's board file
  std::string sonoservo;  ///< this program (default: executable_dir()/sonoservo)
  std::string ctl;        ///< sonoservo-ctl (default: beside this program)
  std::string log_dir;    ///< keep every child's logs here (empty: a temporary folder, removed)
  std::uint64_t seed = 1;
  int subrays = 1;     ///< the scanner's sub-rays (sim world --subrays; 3 costs ~16 volumes/s here)
  bool quick = false;  ///< short windows and fewer runs: a smoke run, not the figures
  bool quiet = false;  ///< no progress lines
  // Windows [s] (the lock-step defaults; --quick shortens them).
  double settle_s = 6.0;
  double hold_s = 8.0;
};

/// One experiment's statistics and what else a reader needs (rates reached, latency lines).
struct RealtimeReport {
  world::ExperimentReport report;  ///< report.error non-empty: it could not run
  std::vector<std::string> notes;  ///< sentences to print under the table
};

struct RealtimeFollowing {
  std::string error;
  world::FollowingResult result;
  world::FollowingOptions options;  ///< what was asked of sim world (speed, tracker)
  std::vector<std::string> notes;
};

/// Table 1: the five locations (two with quick), one sim world, settle + hold per location.
RealtimeReport realtime_table1(const RealtimeOptions& opt);
/// Fig. 8: (48, 50, 85) at 12 rolls over the full turn (4 with quick), a sim world per roll.
RealtimeReport realtime_rotation(const RealtimeOptions& opt);
/// Fig. 9: (40, 50, 50) → (40, 50, 90) at 1, 3, 5, 10 mm/s (5, 10 with quick).
RealtimeReport realtime_velocity(const RealtimeOptions& opt);
/// The port 5 mm off: eq. 2, the closed loop, the closed loop with the online estimate.
RealtimeReport realtime_port(const RealtimeOptions& opt);
/// Probe following (`sim world --scene following` + `track follow`). `variant` gives the
/// freehand ultrasound calibration's error (us_calibration_mm) and EPT (ept: the technician
/// holds still for 14 s from ept_at_s and the follower runs with --ept); either one replaces the
/// occlusion with that hold, so that runs with and without EPT count the same windows.
RealtimeFollowing realtime_following(const RealtimeOptions& opt,
                                     const world::FollowingOptions& variant = {});

}  // namespace sonoservo::host
