// `sonoservo track follow`'s command line (the run is in track_follow.cpp).
#include <CLI/CLI.hpp>

#include "cli/track_follow.hpp"

namespace sonoservo::host {

CLI::App* add_track_follow_command(CLI::App& track, TrackFollowOptions& opt) {
  auto* c = track.add_subcommand(
      "follow",
      "probe following: a freehand probe's marker pose in over OpenIGTLink, GOALs out through "
      "the report's T_GOAL chain (position only on the 5-DOF arm)");
  c->add_option("--igtl", opt.igtl, "OpenIGTLink server to connect to (HOST:PORT)");
  c->add_option("--igtl-listen", opt.igtl_listen, "be the OpenIGTLink server on this port")
      ->check(CLI::Range(0, 65535));
  c->add_option("--controller", opt.controller, "the controller's UDP address HOST:PORT");
  c->add_option("--key", opt.key, "pre-shared key file")->required();
  c->add_option("--calibration", opt.calibration,
                "frame-graph YAML: Tracker→EndEffector, FreehandProbe→FreehandMarker, "
                "RobotProbeGoal→FreehandProbe, RobotProbe→Tracker")
      ->required();
  c->add_option("--board", opt.board, "the controller's board file (default: the 5-DOF arm)");
  c->add_option("--device", opt.device, "the marker's TRANSFORM / POSITION device name");
  c->add_option("--max-age-ms", opt.max_age_ms, "a marker pose older than this is not seen")
      ->check(CLI::Range(1.0, 5000.0));
  c->add_option("--speed", opt.speed_mm_s, "GOAL speed limit [mm/s] (0: the board's)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--alpha", opt.alpha, "α of the goal filter (1: no filter)")
      ->check(CLI::Range(0.01, 1.0));
  c->add_option("--beta", opt.beta, "β of the goal filter")->check(CLI::Range(0.0, 1.0));
  c->add_option("--lead", opt.lead_s, "the goal leads the filtered motion by this [s]")
      ->check(CLI::Range(0.0, 1.0));
  c->add_option("--duration", opt.duration_s, "seconds (0: until interrupted)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--log", opt.log, "CSV per tracker frame");
  c->add_option("--summary", opt.summary,
                "at the end, write the summary as YAML to this file (for scripts)");
  c->add_flag("--no-start", opt.no_start, "the robot is ready: skip start-up, home, view pose");
  c->add_flag("--keep-enabled", opt.keep_enabled, "at the end stop and hold, do not shut down");
  c->add_flag("--quiet", opt.quiet, "print only errors and the summary");
  c->add_flag("--ept", opt.ept,
              "EPT: when the freehand probe is still for 1 s, scan across its beam and correct "
              "the goals by the energy peak");
  c->add_option("--ept-device", opt.ept_device, "EPT: the energy's SENSOR device name");
  c->add_flag("--bmode", opt.bmode,
              "B-mode alignment: correct the goals by the two probes' image dots (POINT "
              "RobotBmode, FreehandBmode)");
  c->add_option("--ept-range", opt.ept_range_mm, "EPT: scan ± this [mm]")
      ->check(CLI::Range(0.5, 10.0));
  c->add_option("--ept-step", opt.ept_step_mm, "EPT: step [mm]")->check(CLI::Range(0.1, 5.0));
  c->add_option("--ept-dwell", opt.ept_dwell_s, "EPT: time per step [s]")
      ->check(CLI::Range(0.05, 5.0));
  return c;
}

}  // namespace sonoservo::host
