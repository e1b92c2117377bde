// `sonoservo track follow`: probe following (the following report, seed 001 §3.7) against a
// running controller. The freehand probe's marker pose arrives from an optical tracker over
// OpenIGTLink (TRANSFORM or POSITION, device "ProbeToTracker" by default, PLUS's
// name for the probe marker in the tracker, T_Tracker_FreehandMarker); the report's chain
//   T_GOAL = T_BE · T_ET · T_MARKER · T_MF · T_FR · T_EG⁻¹
// (world/probe_follow.hpp, the fixed part read from a frame-graph YAML) gives the end-effector
// goal, with T_BE from the controller's joints at the tracker frame's time; an α-β filter with
// a lead smooths it. The controller is position-only: on the 5-DOF arm the goal is T_GOAL's
// translation and the probe's roll about its axis is not controlled (printed at start). A
// marker not seen for --max-age-ms gives GOALs with target invalid: the robot holds.
//
// Two threads joined by a latest-value slot that counts what it drops: acquisition
// (OpenIGTLink in, the goal sent back as TRANSFORM "GoalToRobotBase" for 3D Slicer)
// and control (the session). Latency is measured from each tracker frame's stamp to its GOAL.
#pragma once

#include <string>

namespace CLI {
class App;
}

namespace sonoservo::host {

struct TrackFollowOptions {
  std::string igtl = "127.0.0.1:18944";  ///< OpenIGTLink server to connect to (the tracker's)
  int igtl_listen = -1;                  ///< ≥ 0: be the server on this port instead
  std::string controller = "127.0.0.1:47800";
  std::string key;
  std::string calibration;  ///< frame graph: hand-eye, US calibration, phantom, mock probe
  std::string board;        ///< the controller's board (its kinematics give T_BE)
  std::string device = "ProbeToTracker";
  double max_age_ms = 150.0;  ///< a marker pose older than this is "not seen"
  double speed_mm_s = 0.0;    ///< GOAL speed limit (0: the board's)
  double alpha = 0.35;        ///< α-β filter
  double beta = 0.05;
  double lead_s = 0.15;       ///< the goal leads the filtered motion by this (the path lag) [s]
  double duration_s = 0.0;    ///< 0: until interrupted
  std::string log;            ///< CSV per tracker frame
  bool no_start = false;      ///< skip startup, home and workspace view
  bool keep_enabled = false;  ///< at the end: stop and hold instead of shutting down
  bool quiet = false;
};

CLI::App* add_track_follow_command(CLI::App& track, TrackFollowOptions& opt);
int run_track_follow(const TrackFollowOptions& opt);

}  // namespace sonoservo::host
