// `sonoservo track accuracy`: the tracking pipeline (detect::Detector and detect::PoseFilter)
// against the ground truth of synthetic volumes (sim_us), with an accuracy table.
//
// Sequences are planned by accuracy_plan.hpp (the paper's tip locations plus a grid, depth
// along image z, the instrument dwelling while the marker turns). Every volume is generated,
// detected and filtered (the filter is reset at each segment start: a new placement), and
// compared with its truth. Per noise level the table has rows for all volumes, each paper
// location, depth bands and θ quadrants (of the true pose), and columns for the unfiltered
// poses (every detection with status ok) and the filtered ones (FilteredPose::valid):
// reported / total, axis angle error p50/p95 [deg], tip error RMS/p95 [mm], θ error RMS [deg],
// t error RMS [mm], gross errors (axis > 15°, tip > 3 mm or |θ| > 15°). Then the targets,
// checked on the filtered poses at noise 1.0: axis p95 ≤ 0.5°, tip RMS ≤ 0.5 mm, θ RMS ≤ 3°,
// no gross error, ≥ 1000 volumes.
//
// Seeds: the plan uses `seed`; volume v (global index within a noise level) is generated with
// seed · 1000003 + v, so every noise level sees the same poses and speckle draws.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sonoservo::host {

struct TrackAccuracyOptions {
  std::size_t trials = 1000;            ///< volumes per noise level, split into segments
  std::size_t frames_per_segment = 25;  ///< volumes per placement, at frame_rate_hz
  std::string noise = "1.0";            ///< comma list of ImagingParams::scale_noise levels
  std::string method = "robust";        ///< robust | paper (DetectorOptions::shaft_method)
  unsigned jobs = 1;                    ///< worker threads (each its own Detector and filter)
  std::string csv_path;                 ///< optional: one row per volume
  std::uint64_t seed = 1;
  double theta_rate_deg_s = 36.0;  ///< marker rotation rate within a segment [deg/s]
  double frame_rate_hz = 25.0;     ///< volume rate (filter timestamps) [Hz]
  bool require_targets = false;    ///< exit 3 when a target fails
  bool quiet = false;              ///< print only the target lines and errors
};

/// Runs the command; returns the exit code: 0 done (targets pass or not), 2 bad option,
/// 1 generation or CSV write failure, 3 a target failed and require_targets is set. Messages
/// on stderr name the option and the problem.
int run_track_accuracy(const TrackAccuracyOptions& opt);

/// Parses a comma list of noise levels ("0.5,1,2"); false on an empty list, a non-number or a
/// level outside [0, 10].
bool parse_noise_levels(const std::string& text, std::vector<double>& out);

}  // namespace sonoservo::host
