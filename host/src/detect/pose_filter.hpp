// Temporal filtering of the marker pose over a stream of volumes (docs/detection.md).
//
// The paper's tracker failed with "arbitrarily large tracking error" when two ridges merged and
// noise was taken for a third. Here every volume's detection passes a gate before it may move
// the estimate, and the output says when there is no trustworthy pose instead of inventing one.
//
// State: an α-β filter (constant-rate model) on θ (wrapped on the circle) and on t, each with
// its rate. Per update, with Δt from the caller's timestamps:
//   - predict θ, t by their rates;
//   - a detection that is ok and within the gate (|Δθ| ≤ gate_theta_rad, |Δt| ≤ gate_t_mm of the
//     prediction) corrects the state: x += α·r, rate += β·r/Δt;
//   - an ok detection outside the gate is refused and counted; `reacquire_after` refusals in a
//     row that agree with each other re-initialise the filter on them (the instrument really was
//     turned or moved faster than the gate);
//   - no usable detection: the state coasts on its rates for at most `max_coast` volumes, then
//     the filter loses lock.
// The output is valid only while locked (`lock_after` consistent detections seen) and not
// coasting longer than `max_coast`; the pose is recomposed (eq. 4) from the volume's frame A and
// the filtered θ, t (the shaft line is measured well in every volume; the ridges are not), as
// long as that frame agrees with the last accepted one (shaft gate); otherwise from the last
// accepted frame: a volume whose shaft was found wrongly never moves the reported pose.
//
// Pure logic, no allocation, time as an argument.
#pragma once

#include <cstdint>

#include "detect/detector.hpp"

namespace sonoservo::detect {

struct PoseFilterOptions {
  double alpha = 0.5;            ///< position gain (0, 1]
  double beta = 0.1;             ///< rate gain [0, 2)
  double gate_theta_rad = 0.35;  ///< 20°: innovation gate on θ
  double gate_t_mm = 3.0;        ///< innovation gate on t
  /// Shaft gate: a volume's frame A is trusted only within this angle of the last accepted one
  /// and with its origin within gate_axis_mm of that axis line.
  double gate_axis_rad = 0.17;  // 10°
  double gate_axis_mm = 5.0;
  int lock_after = 2;                 ///< consistent detections before the output is valid
  int max_coast = 5;                  ///< volumes without an accepted detection before unlock
  int reacquire_after = 3;            ///< agreeing gated-out detections that re-initialise
  double max_rate_theta_rad_s = 6.3;  ///< rates are clamped to this (1 turn per second)
  double max_rate_t_mm_s = 50.0;
};

enum class FilterEvent : std::uint8_t {
  kAccepted,     ///< the detection corrected the state
  kGated,        ///< an ok detection outside the gate: refused
  kCoasted,      ///< no usable detection: predicted only
  kInitialised,  ///< (re)started on this detection
  kLost,         ///< coasted too long: no estimate
};

struct FilteredPose {
  bool valid = false;  ///< trust this pose (locked, not coasting too long)
  FilterEvent event = FilterEvent::kLost;
  double theta_rad = 0.0;  ///< filtered θ in [0, 2π)
  double t_mm = 0.0;       ///< filtered t
  double theta_rate_rad_s = 0.0;
  double t_rate_mm_s = 0.0;
  int coasting = 0;               ///< volumes since the last accepted detection
  tracking::InstrumentPose pose;  ///< eq. 4 with this volume's frame A and the filtered θ, t
};

struct PoseFilterCounters {
  std::uint64_t accepted = 0;
  std::uint64_t gated = 0;
  std::uint64_t coasted = 0;
  std::uint64_t initialised = 0;
  std::uint64_t lost = 0;
};

class PoseFilter {
 public:
  explicit PoseFilter(PoseFilterOptions opt = {}, tracking::InstrumentGeometry geometry = {36.0});
  /// Feeds one volume's detection taken at `time_s` (monotonic, seconds).
  FilteredPose update(const Detection& d, double time_s);
  void reset();
  const PoseFilterCounters& counters() const { return counters_; }

 private:
  PoseFilterOptions opt_;
  tracking::InstrumentGeometry geometry_;
  PoseFilterCounters counters_;
  bool initialised_ = false;
  int consistent_ = 0;
  int coasting_ = 0;
  int refused_in_row_ = 0;
  double last_time_s_ = 0.0;
  double theta_ = 0.0, theta_rate_ = 0.0, t_ = 0.0, t_rate_ = 0.0;
  double refused_theta_ = 0.0, refused_t_ = 0.0;
  tracking::InstrumentFrame last_frame_;     // of the last accepted detection
  tracking::InstrumentFrame refused_frame_;  // of the last refused one
  bool frames_agree(const tracking::InstrumentFrame& a, const tracking::InstrumentFrame& b) const;
};

}  // namespace sonoservo::detect
