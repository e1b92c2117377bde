// Instrument detection in one 3D ultrasound volume (docs/detection.md): the pipeline that turns
// voxels into the instrument pose of the servoing paper (seed 000, §II.A–B, §III.A).
//
//   1. Candidates: one pass over the volume keeps the maximum of every 64-voxel run; the grey
//      level that leaves about `max_candidates` voxels is chosen from those maxima and only the
//      runs above it are read again (candidates.hpp).
//   2. Shaft: the paper's threshold + SVD (eq. 5) on the candidates (ShaftMethod::kPaperSvd), or
//      by default a RANSAC line on them, refined on the intensities: the vertical slice through
//      the line is sampled at 2× the voxel rate; the shaft's top-surface echo is located per
//      column (sub-sample peak), the lateral centre per column (symmetric profile), and the
//      axis is the robust line through them moved by the shaft radius (strip.hpp).
//   3. Frame A from the axis and the image box (tracking::frame_a_from_line).
//   4. Marker: in the same slice, the 25 mm window where the surface stands highest above the
//      shaft; its surface contour, filtered; the ridges as the most prominent contour maxima;
//      eqs. 7–8 (tracking::solve_marker_pose) for θ and t with residual, ambiguity, confidence
//      (ridges.hpp).
//   5. Eq. 4: the instrument frame T_i_m and the tip.
//
// Image frame I as in docs/tracking.md: millimetres along the voxel axes from the centre of voxel
// (0, 0, 0), so only the volume's spacing is used (not its origin or direction).
//
// Pure logic: no OS headers. All memory lives in the Detector and is reused: after the first
// volume of a given size, detect() does not allocate.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "detect/edge_solve.hpp"
#include "tracking/instrument_frame.hpp"
#include "tracking/marker_model.hpp"
#include "tracking/marker_pose.hpp"
#include "tracking/shaft_line.hpp"
#include "volume/volume.hpp"

namespace sonoservo::detect {

enum class ShaftMethod : std::uint8_t {
  kPaperSvd,  ///< the paper: every candidate above the threshold, least-squares line (eq. 5)
  kRobust,    ///< RANSAC on the candidates, then sub-voxel refinement on the intensities
};

/// What the ridge search looks for along the contour.
enum class RidgeSignal : std::uint8_t {
  kHeight,     ///< surface height above the sleeve [mm] (the paper's contour)
  kIntensity,  ///< surface echo relative to the sleeve's median echo (taped ridges are brighter)
  kCombined,   ///< height / 0.5 mm + relative echo
};

struct DetectorOptions {
  /// Optional rough direction towards the tip (e.g. the previous volume's axis).
  std::optional<Eigen::Vector3d> tip_direction_hint;

  // Candidates.
  std::size_t max_candidates = 2500;  ///< about this many of the brightest voxels
  /// Per beam, candidates deeper than this below the beam's first one are dropped (comet tail).
  double first_echo_band_mm = 2.5;
  // Shaft line.
  double ransac_inlier_mm = 2.0;      ///< candidate-to-line distance of an inlier
  std::size_t ransac_points = 300;    ///< RANSAC hypotheses are scored on this many
  double min_shaft_length_mm = 20.0;  ///< shorter inlier extent: no instrument
  std::size_t min_shaft_inliers = 40;
  std::uint64_t seed = 1;  ///< RANSAC sampling (deterministic)

  // Instrument geometry (paper: 5 mm shaft, 7 mm marker body with 0.5 mm ridges).
  double shaft_radius_mm = 2.5;
  double sleeve_radius_mm = 3.5;
  double shaft_end_mm = 28.0;  ///< from the marker origin: where the 5 mm part ends
  tracking::MarkerModel marker = tracking::MarkerModel::paper();
  tracking::InstrumentGeometry geometry{36.0};  ///< tip offset from the marker origin [mm]
  /// Eqs. 7–8 limits. The residual limit is tighter than the solver's default (1.5 mm): ridges
  /// measured here are good to about 0.3 mm, and a residual near 1 mm means one of them is not
  /// a ridge (seen at the sleeve ends, where a ridge can sit on the edge).
  tracking::MarkerPoseOptions marker_pose{.max_residual_mm = 0.6};

  // Slice / strip (paper §III.A: "super-sampled by a factor of 2 using linear interpolation").
  double strip_step_mm = 0.3;         ///< sample spacing along the shaft and across
  double strip_half_height_mm = 4.5;  ///< strip extent either side of the surface line
  double contour_smooth_mm = 0.45;    ///< Gaussian σ of the contour filter along the shaft
  double ridge_echo_weight = 1.0;     ///< kCombined: weight of the echo term
  /// A contour maximum lower than this is not a ridge (units of the signal: mm for kHeight).
  double ridge_min_height = 0.2;
  /// More maxima than ridges: refused unless the strongest extra one is below this fraction of
  /// the weakest accepted ridge (noise must not stand in for a merged ridge).
  double ridge_max_extra_ratio = 0.6;
  double surface_clip_mm = 1.0;  ///< surface samples farther off the model are outliers
  /// The marker window's start s measures t as well: t ≈ s + window_t_offset_mm. The offset is
  /// what the blurred sleeve step and the ridges' specular bias leave (on the simulator: median
  /// −0.65 mm, 90 % within ±0.45 mm; calibrate for a real instrument). A solution of eqs. 7–8
  /// farther than max_window_offset_mm from it assigned the ridges wrongly and is refused.
  double window_t_offset_mm = -0.65;
  double max_window_offset_mm = 0.8;
  /// With more contour maxima than ridges, eqs. 7–8 are tried on every choice among the
  /// strongest `max_ridge_choices`; a second choice whose θ differs by more than
  /// `max_choice_spread_rad` and whose residual is below choice_margin × the best's (+ the noise
  /// floor) makes the volume ambiguous: refused.
  double max_choice_spread_rad = 0.26;  // 15°
  double choice_margin = 2.0;
  EdgeSolveOptions edge_solve;  ///< see edge_fallback
  // Shape checks (a smooth 5 mm cylinder with a 1 mm step at the marker), against false poses on
  // other bright structures. Measured on the simulator: surface RMS 0.08–0.1 mm, sheet fraction
  // ≤ 0.02, step 1.05 mm; on the PLUS spine phantom (bone): 0.50 mm, 0.10, 1.02 mm.
  double max_surface_rms_mm = 0.3;   ///< rougher surface contour: not a shaft
  double max_sheet_fraction = 0.15;  ///< more columns bright beside the top: not a shaft
  double min_marker_step = 0.6;      ///< marker step / (sleeve − shaft radius), lower bound
  double max_marker_step = 1.4;      ///< upper bound
  // Small fields, kept together (no padding between the doubles above).
  ShaftMethod shaft_method = ShaftMethod::kRobust;
  RidgeSignal ridge_signal = RidgeSignal::kCombined;
  std::uint8_t min_threshold = 60;  ///< grey level below which nothing is a candidate
  /// When eqs. 7–8 cannot be used (two ridges, or a wrong third one), try two ridges plus the
  /// window position with the third ridge at a sleeve end (edge_solve.hpp).
  bool edge_fallback = true;
  int depth_axis = 1;  ///< image axis pointing away from the scan head (docs/tracking.md)
  /// Candidates with fewer candidate neighbours (of 26) are dropped (speckle, point scatterers).
  int min_candidate_neighbours = 2;
  int max_ridge_choices = 5;  ///< see max_choice_spread_rad
  int refine_iterations = 1;  ///< slice → surface → axis passes (robust method)
};

enum class DetectStatus : std::uint8_t {
  kOk,
  kBadVolume,       ///< not u8 3-D, empty, non-positive spacing (or depth_axis not 0..2)
  kNoInstrument,    ///< no line of bright voxels
  kShaftTooShort,   ///< the line's extent is below min_shaft_length_mm
  kFrameFailed,     ///< frame A undefined (axis along the beam, outside the image, ...)
  kNotAShaft,       ///< the bright line is no cylinder: rough surface or a sheet (bone, walls)
  kMarkerNotFound,  ///< no marker window on the shaft (outside the image or not visible)
  kRidgeCount,      ///< not as many ridges as the model (merged, missing)
  kMarkerRejected,  ///< eqs. 7–8 refused the ridges (ambiguous, inconsistent)
};
std::string_view to_string(DetectStatus s);

/// Per-stage processing time [µs] (zero when the Detector has no clock).
struct StageTimes {
  double candidates_us = 0.0;
  double shaft_us = 0.0;
  double marker_us = 0.0;
  double total_us = 0.0;
};

struct Detection {
  // Members ordered by size (no padding holes).
  tracking::InstrumentPose pose;     ///< T_i_m (eq. 4), tip, axis, confidence
  tracking::InstrumentFrame frame;   ///< frame A
  tracking::LineFit axis;            ///< the shaft axis (not the surface) in I [mm]
  tracking::MarkerPose marker;       ///< θ, t, residual, ambiguity, confidence (eqs. 7–8)
  tracking::RidgeVector ridge_l_mm;  ///< ridge positions along z_A [mm], model order
  StageTimes times;
  std::size_t candidate_count = 0;
  std::size_t connected_count = 0;   ///< candidates with enough candidate neighbours
  std::size_t first_echo_count = 0;  ///< candidates left by the first-echo rule
  std::size_t shaft_inliers = 0;     ///< candidates within ransac_inlier_mm of the axis line
  double surface_rms_mm = 0.0;       ///< RMS of the surface samples about the fitted surface line
  double marker_step_mm = 0.0;       ///< marker window height above the shaft line
  /// Fraction of surface columns whose lateral profile is bright at both ends (a sheet, not a
  /// cylinder: bone, a vessel wall, the probe's own reverberation).
  double sheet_fraction = 0.0;
  double ridge_contrast = 0.0;  ///< 1 − (strongest extra maximum / weakest ridge), [0, 1]
  double window_t_mm = 0.0;     ///< marker-window start along z_A (an estimate of t)
  int ridges_found = 0;         ///< contour maxima above ridge_min_height
  bool edge_solved = false;     ///< θ, t from two ridges and the window (a ridge at a sleeve end)
  DetectStatus status = DetectStatus::kBadVolume;
  std::uint8_t threshold = 0;  ///< candidate grey level chosen for this volume

  bool shaft_ok() const { return frame.ok(); }
  bool ok() const { return status == DetectStatus::kOk; }
};

/// Monotonic time in nanoseconds, supplied by the caller (the library reads no clock).
using ClockFn = std::uint64_t (*)();

class Detector {
 public:
  explicit Detector(DetectorOptions opt = {}, ClockFn clock = nullptr);
  Detector(const Detector&) = delete;
  Detector& operator=(const Detector&) = delete;
  ~Detector();

  /// Finds the instrument in `vol` (u8). The result stays valid until the next call.
  const Detection& detect(const volume::VolumeView& vol);
  const Detection& detect(const volume::Volume& vol) { return detect(vol.view()); }

  const DetectorOptions& options() const { return opt_; }
  /// Replaces the options (e.g. a new tip-direction hint); keeps the scratch memory.
  void set_options(const DetectorOptions& opt);

 private:
  struct Work;
  DetectorOptions opt_;
  ClockFn clock_;
  std::unique_ptr<Work> work_;  // scratch buffers reused between volumes
  Detection result_;
};

}  // namespace sonoservo::detect
