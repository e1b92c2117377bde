// The scenes of `sonoservo track accuracy` (track_accuracy.hpp) and of bench_tracking: tip
// locations like the servoing paper's experiments and seeded, dwelling instrument segments.
//
// Locations are given as (lateral 1, lateral 2, depth) [mm] and placed on the image axes
// ((depth_axis + 1) % 3, (depth_axis + 2) % 3, depth_axis); with depth_axis = 2 that is the
// paper's (x, y, z). The paper's Table 1: (28,50,100), (48,30,100), (48,50,100), (48,70,100),
// (48,50,50); its rotation experiment: (48,50,85). Then a 3×3 lateral grid (20/50/80 % of the
// image width) at depths 45, 85 and 125 mm.
//
// A segment is one placement of the instrument: F volumes at the frame rate in which the tip
// drifts slowly in a straight line (≤ max_step_mm per volume) while the marker turns steadily
// about the shaft. Pitch is drawn in [pitch_min, pitch_max]; pitch, yaw and drift are redrawn
// until the tip and the whole marker sleeve stay inside the image with margin_mm to spare over
// the segment. The segment starts are spread over the circle (golden-ratio steps from a seeded
// offset) so that θ covers 0–360° evenly over a run. Everything follows from the seed.
//
// Pure logic, no I/O.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sim_us/scene.hpp"
#include "sim_us/us_generator.hpp"

namespace sonoservo::host {

struct TrackLocation {
  std::string name;        ///< e.g. "(48,50,100)"
  Eigen::Vector3d tip_mm;  ///< nominal tip position in the image frame
  bool paper = false;      ///< one of the paper's Table 1 / rotation-experiment locations
};

/// The paper's six locations first, then the 3×3×3 grid, for the image of `params`.
std::vector<TrackLocation> accuracy_locations(const sim_us::ImagingParams& params);

struct PlanOptions {
  std::size_t trials = 1000;            ///< volumes in total
  std::size_t frames_per_segment = 25;  ///< volumes per placement (the last may be shorter)
  std::uint64_t seed = 1;
  double frame_rate_hz = 25.0;
  double theta_rate_deg_s = 36.0;  ///< marker rotation rate (the sign alternates per segment)
  double pitch_min_deg = 15.0;     ///< axis angle below the probe-face plane
  double pitch_max_deg = 45.0;
  double max_step_mm = 0.1;  ///< tip drift per volume, at most
  double margin_mm = 3.0;    ///< tip and sleeve surface at least this far inside the image
};

struct SegmentPlan {
  std::size_t index = 0;         ///< segment number
  std::size_t location = 0;      ///< index into the location list
  std::size_t first_volume = 0;  ///< global index of the segment's first volume
  std::size_t frames = 0;
  Eigen::Vector3d tip_mm = Eigen::Vector3d::Zero();   ///< tip at the first volume
  Eigen::Vector3d step_mm = Eigen::Vector3d::Zero();  ///< tip drift per volume
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
  double theta0_rad = 0.0;      ///< θ at the first volume
  double theta_step_rad = 0.0;  ///< θ change per volume
};

struct Plan {
  std::vector<TrackLocation> locations;
  std::vector<SegmentPlan> segments;  ///< locations in turn, volumes in order
  std::string problem;                ///< empty when planned, else what failed
  bool ok() const { return problem.empty(); }
};

/// Plans ceil(trials / frames_per_segment) segments over the locations in turn.
Plan plan_segments(const PlanOptions& opt, const sim_us::ImagingParams& params,
                   const sim_us::InstrumentModel& instrument);

/// The tip, axis (towards the tip) and θ of volume `k` of a segment.
struct FramePose {
  Eigen::Vector3d tip_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double theta_rad = 0.0;  ///< wrapped into [0, 2π)
};
FramePose frame_pose(const SegmentPlan& s, std::size_t k, int depth_axis);

/// True when frame A is defined, and the tip and the sleeve (with its ridges) lie at least
/// `margin_mm` inside the image box, for the instrument at (tip, axis).
bool pose_fits(const Eigen::Vector3d& tip_mm, const Eigen::Vector3d& axis,
               const tracking::ImageBox& box, const sim_us::InstrumentModel& instrument,
               double margin_mm);

}  // namespace sonoservo::host
