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
// With --ept, energy readings (SENSOR), and with --bmode, image pairs' dots (POINT), pass from
// acquisition to control through bounded queues that drop the oldest and count them.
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
  std::string summary;        ///< the end-of-run summary as YAML (track_follow_summary.hpp)
  bool no_start = false;      ///< skip startup, home and workspace view
  bool keep_enabled = false;  ///< at the end: stop and hold instead of shutting down
  bool quiet = false;
  /// EPT refinement (world/ept_follow.hpp): when the freehand probe is still for a second,
  /// scan across its beam on the SENSOR `ept_device` readings and correct later goals.
  bool ept = false;
  std::string ept_device = "EptEnergy";
  double ept_range_mm = 4.0;
  double ept_step_mm = 1.0;
  double ept_dwell_s = 0.3;
  /// B-mode alignment (world/bmode_align.hpp): the two probes' image dots as POINT messages
  /// (lateral x, axial z in each image; the same timestamp for one image pair).
  bool bmode = false;
  std::string bmode_robot_device = "RobotBmode";
  std::string bmode_freehand_device = "FreehandBmode";
};

CLI::App* add_track_follow_command(CLI::App& track, TrackFollowOptions& opt);
int run_track_follow(const TrackFollowOptions& opt);

}  // namespace sonoservo::host
