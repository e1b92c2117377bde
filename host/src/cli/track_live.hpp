// `sonoservo track live`: instrument servoing (the servoing paper) against a running
// controller. Volumes arrive over OpenIGTLink (IMAGE, as a client of a PLUS server or of
// `sonoservo sim world`, or as a server on 18944); the tracker finds the instrument; the servo
// policy (host/src/world/servo_policy.hpp) turns the image error into GOALs through the
// registration; the tracked instrument goes back as TRANSFORM "InstrumentToImage" for 3D
// Slicer; targets come from the command line, a file, or POINT / TRANSFORM ("Target…")
// messages.
//
// Three threads, as the paper's asynchronous loops: acquisition (OpenIGTLink), analysis
// (tracking) and control (the session with the controller), joined by latest-value slots that
// count what they drop. Latency is measured from each volume's timestamp to its GOAL leaving
// and to the first STATE that shows the controller applied it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace sonoservo::host {

struct TrackLiveOptions {
  /// OpenIGTLink server to connect to (PLUS: volumes). Empty: 127.0.0.1:18944, unless
  /// igtl_listen is set, which then is the only endpoint.
  std::string igtl;
  int igtl_listen = -1;        ///< ≥ 0: also be a server on this port (3D Slicer: targets in)
  std::string igtl_port_file;  ///< write the server's port here (igtl_listen 0: any free port)
  std::string controller = "127.0.0.1:47800";
  std::string key;
  std::string calibration;  ///< frame-graph YAML holding the registration
  std::string image_frame = "Image";
  std::string robot_frame = "Robot";
  std::vector<double> targets;  ///< x,y,z triples [mm, image frame]
  std::string targets_file;     ///< CSV: x,y,z[,dwell_s[,speed_mm_s]] per line
  double dwell_s = 8.0;         ///< per target
  double speed_mm_s = 0.0;      ///< GOAL speed limit (0: the board's)
  double gain = 0.8;
  double waypoints_mm = 0.0;
  bool absolute = false;  ///< the paper's eq. 2 instead of the closed loop
  std::string board;      ///< the controller's board (for --online-port)
  bool online_port = false;
  double duration_s = 0.0;  ///< 0: until the targets are done (or interrupted)
  std::string log;          ///< CSV per analysed volume (wall_ns, stamp_ns: wall clock [ns])
  std::string port_log;     ///< CSV per port estimate sent: wall_ns, port x, y, z [mm], accepted
  int depth_axis = 1;
  bool no_start = false;      ///< skip startup and home (the robot is ready)
  bool keep_enabled = false;  ///< at the end: stop and hold instead of shutting down
  bool quiet = false;
};

CLI::App* add_track_live_command(CLI::App& track, TrackLiveOptions& opt);
int run_track_live(const TrackLiveOptions& opt);

}  // namespace sonoservo::host
