// The result of a `sonoservo calib` subcommand: the transforms it found and an accuracy report,
// printed for a person and written as YAML (the frame-graph schema of calib/frame_yaml.hpp with
// a `report:` section) and, on request, merged into a PLUS XML configuration.
#pragma once

#include <Eigen/Geometry>
#include <span>
#include <string>
#include <vector>

namespace sonoservo::host {

struct CalibOptions;

class CalibOutput {
 public:
  explicit CalibOutput(std::string command) : command_(std::move(command)) {}

  /// A calibrated transform T_to_from with its RMS error [mm] (NaN if unknown).
  void transform(const std::string& from, const std::string& to, const Eigen::Isometry3d& to_from,
                 double error_mm);
  /// For the PLUS form only: the transform with its pixel scale, T_to_from · diag(scale), e.g.
  /// ImageToProbe with the image in pixels (PLUS and Slicer expect that), replacing the rigid
  /// transform of the same frames (whose image frame is in mm) in the XML.
  void scaled_transform(const std::string& from, const std::string& to,
                        const Eigen::Isometry3d& to_from, const Eigen::Vector3d& scale,
                        double error_mm);
  /// Report entries, printed as "  name: value unit" and written under `report:`.
  void value(const std::string& name, double v, const std::string& unit = "");
  void vector(const std::string& name, const Eigen::Vector3d& v, const std::string& unit = "");
  void text(const std::string& name, const std::string& v);
  /// Mean, RMS and max of `residuals` under `name` (e.g. "residual_mm").
  void stats(const std::string& name, std::span<const double> residuals,
             const std::string& unit = "mm");

  /// Prints the report (unless quiet), writes --out and --plus-xml. Returns the exit code.
  int finish(const CalibOptions& opt) const;

 private:
  struct Entry {
    std::string name, value, unit;
  };
  struct Xf {
    std::string from, to;
    Eigen::Isometry3d to_from;
    double error_mm;
  };
  struct Scaled {
    std::string from, to;
    Eigen::Isometry3d to_from;
    Eigen::Vector3d scale;
    double error_mm;
  };
  std::string command_;
  std::vector<Scaled> scaled_;
  std::vector<Xf> transforms_;
  std::vector<Entry> entries_;
};

/// Prints "calib COMMAND: PROBLEM" on stderr and returns 1 (bad data or degenerate input).
int calib_fail(const std::string& command, const std::string& problem);

}  // namespace sonoservo::host
