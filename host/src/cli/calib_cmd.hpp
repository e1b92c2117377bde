// `sonoservo calib <pivot|register|us-pointer|mock-probe|hand-eye|marker|port|ept|chain-error>`
// (docs/calibration.md): reads CSV or PLUS sequence files, prints the result with an accuracy
// report, writes the result YAML atomically and optionally merges it into a PLUS XML config.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace sonoservo::host {

struct CalibOptions {
  std::string command;  ///< the subcommand that ran
  // Outputs, shared by every subcommand.
  std::string out;       ///< result YAML (frame-graph YAML plus a `report:` section)
  std::string plus_xml;  ///< PLUS config to write, or to merge the transforms into if it exists
  bool quiet = false;
  // Names of the frames of the result (defaults per subcommand).
  std::string from;
  std::string to;
  // Inputs.
  std::string poses;     ///< pivot: pose series (CSV or SEQUENCE:FromToTo)
  std::string moving;    ///< register: points in the moving frame
  std::string fixed;     ///< register: the same points in the fixed frame
  std::string robot;     ///< hand-eye / marker: robot poses
  std::string tracker;   ///< hand-eye: tracker (camera) poses; marker: marker poses in the image
  std::string data;      ///< us-pointer: observations
  std::string evaluate;  ///< us-pointer: held-out observations of one fixed target
  std::vector<double> truth;  ///< us-pointer: that target's true position x,y,z [mm]
  std::string points;         ///< mock-probe: origin, +x and +y points
  std::string lines;          ///< port: shaft lines
  std::string profile;        ///< ept: position and energy
  std::string chain;          ///< chain-error: chain description YAML
  // Parameters.
  double outlier_mm = 0.0;
  double fle_mm = 0.0;              ///< register: FLE RMS for the predicted TRE
  std::vector<double> target;       ///< register / chain-error: a point x,y,z [mm]
  std::string method = "refined";   ///< hand-eye: tsai, park, daniilidis, refined
  std::string fit = "gaussian";     ///< ept: gaussian or parabolic
  double max_dt_s = 0.005;          ///< pairing tolerance of two pose series [s]
  double c_medium_m_s = 1540.0;     ///< us-pointer: speed of sound in the medium
  double c_scanner_m_s = 1540.0;    ///< us-pointer: speed the scanner assumes
  std::vector<double> scale_mm_px;  ///< us-pointer: fixed sx,sy [mm/px] (empty: estimate)
  std::size_t samples = 20000;      ///< chain-error: Monte Carlo samples
  std::uint64_t seed = 1;           ///< chain-error: Monte Carlo seed
  bool no_robust = false;           ///< pivot: plain least squares only
};

/// Adds the `calib` command and its subcommands to `app`, filling `opt` when parsed.
CLI::App* add_calib_command(CLI::App& app, CalibOptions& opt);
/// Runs the parsed subcommand. 0 success, 1 failed (bad data, degenerate input), 2 bad option.
int run_calib(const CalibOptions& opt);

// One function per subcommand (calib_*_cmd.cpp).
int run_calib_pivot(const CalibOptions& opt);
int run_calib_register(const CalibOptions& opt);
int run_calib_port(const CalibOptions& opt);
int run_calib_ept(const CalibOptions& opt);
int run_calib_hand_eye(const CalibOptions& opt);
int run_calib_marker(const CalibOptions& opt);
int run_calib_mock_probe(const CalibOptions& opt);
int run_calib_us_pointer(const CalibOptions& opt);
int run_calib_chain_error(const CalibOptions& opt);

}  // namespace sonoservo::host
