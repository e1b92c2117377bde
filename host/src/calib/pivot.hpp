// Pivot calibration of a tracked stylus (docs/calibration.md): the stylus tip is held in a
// divot and the stylus rotated about it; from the tracked poses T_tracker_stylus the tip offset
// in the stylus frame and the pivot point in the tracker frame follow by least squares.
// Lengths in mm. Pure: Eigen only, no exceptions.
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "calib/rigid.hpp"

namespace sonoservo::host::calib {

struct PivotOptions {
  /// Robust reweighting rounds after the plain least-squares solution (0 = plain LSQ).
  int irls_iterations = 10;
  /// Tukey biweight cut-off in robust standard deviations of one residual axis: a pose whose
  /// residual distance exceeds tukey_c * s gets weight 0 (s = median distance / 1.538, the
  /// median of a 3-D Gaussian distance being 1.538 sigma).
  double tukey_c = 8.0;
  /// Fewest degrees of rotation spread accepted.
  double min_spread_deg = 10.0;
};

struct PivotResult {
  bool ok = false;
  std::string error;  ///< Why ok is false, as a sentence; empty when ok.
  Eigen::Vector3d tip_stylus_mm = Eigen::Vector3d::Zero();     ///< Tip in the stylus frame.
  Eigen::Vector3d pivot_tracker_mm = Eigen::Vector3d::Zero();  ///< Pivot in the tracker frame.
  /// Residual distances |R_i tip + t_i - pivot| [mm]: RMS, mean and max over the poses with a
  /// non-zero weight (the robust inliers).
  double rms_mm = 0.0;
  double mean_mm = 0.0;
  double max_mm = 0.0;
  std::vector<double> residuals_mm;  ///< Per pose, in the input order (outliers included).
  std::vector<double> weights;       ///< Final robust weight per pose in [0, 1].
  /// Rotation spread [deg]: twice the largest angle of a pose from the mean rotation (the
  /// largest pairwise angle for a sweep symmetric about the mean).
  double rotation_spread_deg = 0.0;
  /// Covariance of tip_stylus_mm [mm²]: the tip block of s² (AᵀWA)⁻¹ (AᵀW²A) (AᵀWA)⁻¹ (the
  /// weighted-LSQ covariance; s² (AᵀA)⁻¹ when every weight is 1), with s² the residual variance
  /// per axis over the n_w poses with w > 0: Σ |r_i|² / (3 n_w - 6).
  Eigen::Matrix3d tip_covariance_mm2 = Eigen::Matrix3d::Zero();
};

/// Pivot calibration from tracked stylus poses T_tracker_stylus: solves
///   [R_i  -I] [tip_stylus; pivot_tracker] = -t_i   (i = 1..n)
/// by linear least squares (via the normal equations), then reweights the poses by IRLS with
/// Tukey biweights on the residual distance (options.irls_iterations rounds, or fewer once the
/// solution moves less than 0.1 µm) so that a few bad poses do not bias the result. Fails with a
/// message on fewer than 4 poses, non-finite poses, a rotation spread under min_spread_deg, or
/// rotations about a single axis only (the tip is then not determined along that axis: the
/// smallest eigenvalue of the tip block's Schur complement I - MᵀM, M = mean R_i, is under
/// 1e-3).
PivotResult calibrate_pivot(std::span<const Iso3> tracker_stylus, const PivotOptions& options = {});

}  // namespace sonoservo::host::calib
