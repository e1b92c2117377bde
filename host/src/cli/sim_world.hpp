// `sonoservo sim world`: the simulated set-up of the servoing paper in real time (docs/
// experiments.md). Starts `sonoservo-ctl` on the simulated robot (with --sim-truth, so the
// plant's true joints are readable), and runs a simulated 3D ultrasound scanner that images
// the instrument at the robot's true pose, 25 volumes/s, served as OpenIGTLink IMAGE (device
// "Image") to any client (`sonoservo track live`, 3D Slicer). The registration a bench
// calibration would give (with a configurable error) is written for the tracker to use.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace sonoservo::host {

struct SimWorldOptions {
  std::string ctl_path;                ///< sonoservo-ctl (default: beside this executable)
  std::string board;                   ///< default: the PHANToM Premium 1.5 board
  std::string key;                     ///< key file to use (created when absent)
  std::string listen = "127.0.0.1:0";  ///< the controller's UDP address
  std::string ctl_port_file;           ///< write the controller's UDP port here
  int igtl_port = 18944;               ///< OpenIGTLink server port (0: any free one)
  std::string igtl_port_file;          ///< write the OpenIGTLink port here
  std::string calibration_out;         ///< registration YAML (frame graph: Image → Robot)
  std::string ctl_log;                 ///< the controller's event log (its --log)
  double rate_hz = 25.0;
  double duration_s = 0.0;                           ///< 0: until SIGINT/SIGTERM
  std::vector<double> port_error_mm{0.0, 0.0, 0.0};  ///< the controller's port is off by this
  double registration_error_deg = 0.2;
  double registration_error_mm = 0.5;
  double noise = 1.0;
  int subrays = 1;  ///< the simulator's partial-volume sub-rays (3: its own quality, slower)
  std::uint64_t seed = 1;
  bool quiet = false;
  /// Per-volume truth CSV (instrument scene) or per-frame truth CSV (following scene).
  std::string truth_log;
  double theta_deg = -1.0;  ///< instrument roll [deg] (−1: the scanner's default)
  // The probe-following scene (`--scene following`, sim_world_following.cpp).
  std::string scene = "servo";      ///< "servo" (instrument, PHANToM) or "following" (arm5)
  double tracker_rate_hz = 20.0;    ///< optical tracker frames per second
  double tracker_rms_mm = 0.23;     ///< its point noise (3-D RMS)
  double probe_speed_mm_s = 10.0;   ///< the freehand probe's peak speed
  std::vector<double> occlude_s{};  ///< from,to [s]: the marker is hidden in this window
  std::vector<double> hold_s{};     ///< at,for [s]: the technician holds the probe still
  double us_cal_error_mm = 0.36;    ///< size of the freehand ultrasound calibration's error
  bool bmode = false;               ///< publish both probes' B-mode image dots (POINT)
  bool bmode_images = false;        ///< publish both probes' B-mode images instead (IMAGE)
};

CLI::App* add_sim_world_command(CLI::App& sim, SimWorldOptions& opt);
int run_sim_world(const SimWorldOptions& opt);
/// The following scene (called by run_sim_world for --scene following).
int run_sim_world_following(const SimWorldOptions& opt);

}  // namespace sonoservo::host
