// Ridge positions from the marker's surface contour (docs/detection.md, "Ridges"; paper
// §II.B, §III.A: "the contour of the instrument surface is found ... and filtered. Finally, the
// ridge locations are determined from this contour").
//
// Over the marker window found by the surface fit, the contour is the surface height minus the
// sleeve level (the shaft line + Δ); columns without a surface are filled from their neighbours.
// It is filtered with a Gaussian along the shaft, and its local maxima are the ridge candidates,
// refined to sub-sample by a parabola. Candidates are taken strongest first, at least `min_gap_mm`
// apart. A ridge must stand `min_height_mm` above the sleeve; the count of such maxima is
// reported as is: if it differs from the model's, the caller refuses the marker rather than
// guess (two merged ridges must not turn a speckle bump into the third one, the failure the
// paper reports). The strongest rejected maximum is reported too, so a weak third ridge and a
// strong fourth bump both lower the confidence.
//
// Pure logic, no allocation once the buffers have grown.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "detect/detector.hpp"
#include "detect/strip.hpp"
#include "detect/surface_fit.hpp"

namespace sonoservo::detect {

struct RidgeOptions {
  double echo_weight = 1.0;  ///< kCombined: weight of the relative echo against height / 0.5 mm
  RidgeSignal signal = RidgeSignal::kHeight;
  double smooth_sigma_mm = 0.45;  ///< Gaussian filter of the contour along the shaft
  double min_height_mm = 0.12;    ///< a ridge stands at least this above the sleeve
  double min_gap_mm = 2.0;        ///< ridges closer than this are one ridge
  double margin_mm = 1.0;         ///< searched beyond each end of the marker window
};

inline constexpr std::size_t kMaxRidgeCandidates = 8;

struct RidgeSearch {
  int found = 0;  ///< maxima above min_height, at most kMaxRidgeCandidates
  std::array<double, kMaxRidgeCandidates> u_mm{};  ///< their positions along u, strongest first
  std::array<double, kMaxRidgeCandidates> height_mm{};  ///< their filtered heights above the sleeve
  double strongest_rejected_mm = 0.0;  ///< highest maximum not taken (too close or too low)
};

RidgeSearch find_ridges(std::span<const Column> cols, const SurfaceFit& fit,
                        const SurfaceProfile& profile, const RidgeOptions& opt,
                        std::vector<float>& scratch);

}  // namespace sonoservo::detect
