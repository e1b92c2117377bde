// Per-volume records of `sonoservo track accuracy` (track_accuracy.hpp) and their reports: the
// CSV rows, the accuracy table and the target checks.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include "cli/accuracy_plan.hpp"
#include "cli/accuracy_stats.hpp"
#include "detect/detector.hpp"
#include "detect/pose_filter.hpp"

namespace sonoservo::host {

/// One volume: its truth, the detection, the filter output and their errors.
struct VolumeRecord {
  std::size_t segment = 0;
  std::size_t frame = 0;   ///< index within the segment
  std::uint64_t seed = 0;  ///< generator seed of the volume
  double time_s = 0.0;     ///< filter timestamp (from the segment start)
  Eigen::Vector3d true_tip_mm = Eigen::Vector3d::Zero();
  double true_theta_rad = 0.0;
  double true_t_mm = 0.0;
  double true_depth_mm = 0.0;  ///< tip coordinate along the depth axis
  detect::DetectStatus status = detect::DetectStatus::kBadVolume;
  bool raw_ok = false;  ///< detection status ok
  PoseError raw;        ///< errors of the detection (when raw_ok)
  double confidence = 0.0;
  bool filt_valid = false;  ///< FilteredPose::valid
  detect::FilterEvent event = detect::FilterEvent::kLost;
  PoseError filt;  ///< errors of the filtered pose (when filt_valid)
  detect::StageTimes times;
  double detect_ms = 0.0;    ///< wall time of Detector::detect
  double generate_ms = 0.0;  ///< wall time of sim_us::generate
};

/// Errors of a pose (tip, axis towards the tip, θ, t) against the truth.
PoseError pose_error(const Eigen::Vector3d& tip_mm, const Eigen::Vector3d& axis, double theta_rad,
                     double t_mm, const Eigen::Vector3d& true_tip_mm,
                     const Eigen::Vector3d& true_axis, double true_theta_rad, double true_t_mm);

void write_csv_header(std::FILE* f);
void write_csv_rows(std::FILE* f, double noise, const std::vector<VolumeRecord>& records,
                    const Plan& plan);

/// The summaries of one table row, unfiltered and filtered.
struct RowSummary {
  std::string name;
  ErrorSummary raw;
  ErrorSummary filt;
};

/// The table rows for one noise level: all, each paper location, depth bands, θ quadrants.
std::vector<RowSummary> table_rows(const std::vector<VolumeRecord>& records, const Plan& plan);

/// Prints the table and the timing medians of one noise level.
void print_table(double noise, const std::vector<RowSummary>& rows,
                 const std::vector<VolumeRecord>& records);

/// Prints the target lines for the filtered "all" row of noise 1.0 (`all` null: not run);
/// returns true when every target passes.
bool check_targets(const RowSummary* all, std::size_t min_trials);

}  // namespace sonoservo::host
