// Paired-point rigid registration (docs/calibration.md): the least-squares rotation and
// translation that map a set of "moving" points (e.g. fiducials in a CAD/CT model) onto their
// "fixed" counterparts (e.g. the same fiducials touched with a tracked stylus), with optional
// iterative outlier rejection, per-point and leave-one-out errors, and the Fitzpatrick–West–
// Maurer (1998) predictions of FRE and TRE. Lengths in mm. Pure: Eigen only, no exceptions.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "calib/rigid.hpp"

namespace sonoservo::host::calib {

struct RegistrationOptions {
  /// Residual [mm] above which the worst point is dropped and the registration redone; 0 = keep
  /// every point. Rejection repeats while the worst remaining residual exceeds the threshold and
  /// more than min_points points remain (one point per round, at most n - min_points rounds).
  double outlier_threshold_mm = 0.0;
  /// Fewest points a registration may use (values below 3 are treated as 3).
  std::size_t min_points = 3;
};

struct RegistrationResult {
  bool ok = false;
  std::string error;                     ///< Why ok is false, as a sentence; empty when ok.
  Iso3 fixed_moving = Iso3::Identity();  ///< T_fixed_moving: p_fixed ≈ T * p_moving.
  double fre_rms_mm = 0.0;   ///< Fiducial registration error over the inliers: RMS [mm].
  double fre_mean_mm = 0.0;  ///< Mean over the inliers [mm].
  double fre_max_mm = 0.0;   ///< Largest inlier residual [mm].
  /// |T * moving_i - fixed_i| [mm] for every point (outliers included), in the input order.
  std::vector<double> residuals_mm;
  /// Leave-one-out TRE [mm]: for an inlier i, the registration of the other inliers evaluated
  /// at point i; for an outlier, its residual under the inlier registration. NaN where the
  /// other inliers are too few or degenerate to register.
  std::vector<double> loo_tre_mm;
  std::vector<bool> inlier;  ///< false for the points the outlier rejection dropped.
  std::size_t inliers = 0;   ///< Number of true entries in inlier.
};

/// Registers moving onto fixed (same size, paired by index) with the SVD method of Arun, Huang
/// & Blostein (1987) / Umeyama (1991), including the reflection guard (det R = +1). Fails with
/// a message on: fewer than 3 (or min_points) points, sizes that differ, non-finite values,
/// points that all coincide, or collinear points (ratio of the 2nd to the 1st singular value
/// of the centred set below 1e-3), in either set.
RegistrationResult register_points(std::span<const Eigen::Vector3d> moving,
                                   std::span<const Eigen::Vector3d> fixed,
                                   const RegistrationOptions& options = {});

/// Predicted RMS target registration error [mm] at target (in the fiducials' frame) for
/// fiducials localised with RMS 3D error fle_rms_mm: Fitzpatrick, West & Maurer 1998
/// ("Predicting error in rigid-body point-based registration", IEEE TMI 17(5)),
///   <TRE²(r)> ≈ <FLE²>/N · (1 + 1/3 Σ_k d_k²/f_k²),
/// d_k = distance of the target from principal axis k of the fiducial configuration, f_k = RMS
/// distance of the fiducials from that axis. NaN for fewer than 3 fiducials or a degenerate
/// (collinear) configuration.
double predicted_tre_rms(std::span<const Eigen::Vector3d> fiducials, double fle_rms_mm,
                         const Eigen::Vector3d& target);

/// Expected RMS fiducial registration error [mm] with n fiducials of RMS 3D localisation
/// error fle_rms_mm: <FRE²> = (1 - 2/N) <FLE²> (same paper).
/// NaN for n < 3.
double expected_fre_rms(std::size_t n, double fle_rms_mm);

}  // namespace sonoservo::host::calib
