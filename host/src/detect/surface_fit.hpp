// The shaft axis from the surface contour of the slice (docs/detection.md, "Axis refinement").
//
// Along the slice the surface facing the transducer stands at a known height above the axis:
// the shaft radius, one step higher (the sleeve minus the shaft radius) over the marker, and the
// shaft again for the few millimetres after it; the cannula beyond is too faint to trust. So the
// measured heights h(u) follow
//
//   h(u) = a + b·u + g(u − s),   g(z) = Δ for 0 ≤ z ≤ L (the marker), 0 elsewhere up to
//                                shaft_end, columns beyond s + shaft_end not used,
//
// with a + b·u the shaft surface line, s the marker origin along u and Δ = sleeve − shaft radius.
// For every s on the column grid, (a, b) is the least-squares solution (prefix sums make each s
// O(1)); the best s is then refined with a, b by iteratively re-weighted least squares that
// drops columns more than `clip_mm` off (speckle peaks, reverberation, the tip). The lateral
// centres x(u) get a robust line x = c + e·u the same way. The axis is then
// (x, y) = (c + e·u, a + b·u − shaft radius) in the slice frame.
//
// Pure logic, no allocation.
#pragma once

#include <cstddef>
#include <span>

#include "detect/strip.hpp"

namespace sonoservo::detect {

/// The surface profile of the instrument relative to the shaft surface.
struct SurfaceProfile {
  double step_mm = 1.0;        ///< Δ: sleeve radius − shaft radius
  double length_mm = 25.0;     ///< L: marker length
  double shaft_end_mm = 28.0;  ///< from the marker origin: end of the part of shaft radius
};

struct SurfaceFit {
  bool ok = false;
  double a_mm = 0.0;    ///< shaft surface height at u = 0
  double b = 0.0;       ///< its slope (dh/du)
  double s_mm = 0.0;    ///< marker origin along u
  double rms_mm = 0.0;  ///< RMS residual of the inlier columns
  std::size_t inliers = 0;
  /// Mean height of the marker window above the shaft line [mm] (≈ Δ when the marker is there).
  double marker_step_mm = 0.0;
  std::size_t marker_columns = 0;  ///< surface columns inside the marker window
  bool lateral_ok = false;
  double c_mm = 0.0;  ///< lateral offset at u = 0
  double e = 0.0;     ///< lateral slope
  std::size_t lateral_inliers = 0;
};

/// Fits the height model and the lateral line to the columns (u ascending, step constant).
/// `s_min_mm`/`s_max_mm` bound the marker origin (the whole marker inside the strip).
SurfaceFit fit_surface(std::span<const Column> cols, const SurfaceProfile& profile, double s_min_mm,
                       double s_max_mm, double clip_mm);

}  // namespace sonoservo::detect
