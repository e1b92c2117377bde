// The marker pose when one ridge sits on an end of the sleeve (docs/detection.md, "A ridge at
// the sleeve's end").
//
// The paper's marker puts its ridges right up to the sleeve's ends: ridge 2 reaches z_M = 0 at
// θ = 270° and ridge 0 reaches z_M = 25 mm at θ = 210°. There the ridge's bump is cut by the end
// of the sleeve and merges into the step down to the shaft, so the contour has only two clear
// ridges — or two and a speckle bump, which the paper's method would take for the third ridge
// ("arbitrarily large tracking error"). Eqs. 7–8 with two ridges leave θ ambiguous.
//
// What resolves it: the marker window's own position s (where the 1 mm step of the sleeve
// starts, from the surface fit) measures t independently of the ridges, and the missing ridge
// must be at an end. So for every pair of the strongest contour maxima and every assignment of
// the pair to two model ridges whose third ridge would then lie within `edge_zone_mm` of a
// sleeve end, θ is found on a grid minimising
//
//   Σ_k (l_k − f_{i_k}(θ) − t)² / σ_l² + (s − t)² / σ_s²,   t the weighted least-squares value,
//
// then refined. The best and the best other θ at least `min_separation_rad` away give an
// ambiguity ratio like eqs. 7–8's. Refused unless the best is unique and its normalised
// residual is small.
//
// Pure logic, no allocation.
#pragma once

#include <array>
#include <numbers>
#include <span>

#include "tracking/marker_model.hpp"

namespace sonoservo::detect {

struct EdgeSolveOptions {
  double sigma_l_mm = 0.3;    ///< ridge position noise
  double sigma_s_mm = 0.25;   ///< marker-window position noise (after its offset)
  double edge_zone_mm = 1.2;  ///< the missing ridge lies within this of a sleeve end
  double max_residual = 2.0;  ///< largest normalised RMS residual (units of σ)
  double max_ambiguity = 0.2;
  double min_separation_rad = std::numbers::pi / 6.0;
};

struct EdgeSolve {
  bool ok = false;
  double theta_rad = 0.0;
  double t_mm = 0.0;
  double residual = 0.0;            ///< normalised RMS residual of the best hypothesis
  double alternative = 0.0;         ///< of the best one ≥ min_separation away
  double ambiguity = 1.0;           ///< (residual + 1) / (alternative + 1)
  int missing_ridge = -1;           ///< model index of the ridge taken to be at a sleeve end
  std::array<double, 2> used_mm{};  ///< the two ridge positions used
};

/// `ridge_mm`: contour maxima positions along z_A (any order, at most 4 are used); `s_mm`: the
/// marker window's origin along z_A. Works for three-ridge models only (ok = false otherwise).
EdgeSolve solve_with_window(const tracking::MarkerModel& m, std::span<const double> ridge_mm,
                            double s_mm, const EdgeSolveOptions& opt = {});

}  // namespace sonoservo::detect
