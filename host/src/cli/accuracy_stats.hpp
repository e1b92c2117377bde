// Statistics for `sonoservo track accuracy` (track_accuracy.hpp) and the latency figures of
// `track live` / `track follow`: RMS, percentiles and the per-row summary of the accuracy
// table. Pure logic, no I/O.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace sonoservo::host {

/// Root mean square of `v`; 0 for an empty span.
double rms(std::span<const double> v);

/// The p-th percentile (p in [0, 100]) of `v` with linear interpolation between the order
/// statistics (p = 50: median; the same definition as numpy's default). 0 for an empty `v`.
/// `v` is taken by value and sorted.
double percentile(std::vector<double> v, double p);

/// Errors of one reported pose against the ground truth.
struct PoseError {
  double axis_deg = 0.0;   ///< angle between the detected and the true axis (towards the tip)
  double tip_mm = 0.0;     ///< distance between the detected and the true tip
  double theta_deg = 0.0;  ///< signed θ error, in (−180, 180] (tracking::angle_difference_rad)
  double t_mm = 0.0;       ///< signed t error
};

/// What counts as a gross error (any one of them).
struct GrossLimits {
  double axis_deg = 15.0;
  double tip_mm = 3.0;
  double theta_deg = 15.0;
};

bool is_gross(const PoseError& e, const GrossLimits& limits = {});

/// One row of the accuracy table: `reported` of `total` volumes had a pose; the error figures
/// are over the reported ones (0 when none).
struct ErrorSummary {
  std::size_t total = 0;     ///< volumes in the row
  std::size_t reported = 0;  ///< volumes with a pose (detection ok, or filter output valid)
  std::size_t gross = 0;     ///< reported poses with a gross error
  double axis_p50_deg = 0.0;
  double axis_p95_deg = 0.0;
  double tip_rms_mm = 0.0;
  double tip_p95_mm = 0.0;
  double theta_rms_deg = 0.0;
  double t_rms_mm = 0.0;

  /// reported / total (0 when total is 0).
  double report_rate() const;
  /// gross / reported (0 when nothing was reported).
  double gross_rate() const;
};

/// Summarises the errors of the reported poses of a row of `total` volumes.
ErrorSummary summarize(std::span<const PoseError> reported, std::size_t total,
                       const GrossLimits& limits = {});

}  // namespace sonoservo::host
