// Single-point-target pointer ultrasound calibration (report 001 §3.5): a pivot-calibrated
// pointer tip is held in the image plane; the tracker gives the tip in its reference frame and
// the probe marker's pose, the image gives the tip's pixel. The unknowns are T_marker_image and
// the pixel scaling. Eigen only; errors come back in the result, nothing throws.
//
// Image frame (as in §3.5.2 step 13): origin at the top centre of the image (on the transducer
// face), x lateral (pixel u, measured from the centre column), y axial = depth (pixel v, from the
// top row), z elevation (out of plane; pixel w for a 3D volume, 0 for a B-mode image).
//
// Model, per observation i:  T_ref_marker_i^-1 * p_tip_ref_i = T_marker_image * q_i,
//   q_i = [sx*u_i, sy*v_i*k, sz*w_i],  k = c_medium / c_scanner.
//
// Speed of sound. The scanner turns the echo time t into a depth with its assumed speed:
// d_shown = c_scanner*t/2. The echo really travelled d = c_medium*t/2, so the true depth is
// d = d_shown * c_medium / c_scanner. In water at room temperature (~1480-1490 m/s) echoes come
// back later than in tissue (1540 m/s) and the scanner shows the target too deep; k < 1 shortens
// it. Report 001 (§3.5.2 f) writes R = 1540 / S_medium and d = d_measured * R, which is the
// inverse factor (it would lengthen depths in water by ~4 %); this code uses k = 1/R =
// c_medium / c_scanner. sx, sy, sz are the scanner's pixel spacings [mm/px] of the displayed
// image (as if the medium had c_scanner), so a correct c_medium leaves sy at its true value.
// Only the axial axis is scaled: the lateral position of a linear array is set by the element
// positions, not by a time of flight.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "calib/rigid.hpp"

namespace sonoservo::host::calib {

/// Settings of calibrate_us_pointer.
struct UsPointerOptions {
  double c_medium_m_s = 1540.0;   ///< speed of sound in the medium imaged [m/s] (water ~1480-1490)
  double c_scanner_m_s = 1540.0;  ///< speed of sound the scanner assumes [m/s]
  bool fix_scale = false;         ///< true: use sx/sy/sz below instead of estimating them
  double sx_mm_px = 0.0;          ///< lateral pixel spacing [mm/px] (used when fix_scale)
  double sy_mm_px = 0.0;  ///< axial pixel spacing of the displayed image [mm/px] (fix_scale)
  double sz_mm_px = 0.0;  ///< elevation voxel spacing [mm/px] (3D volumes, fix_scale)
  /// > 0: while the worst residual exceeds this [mm], that observation is dropped and the fit
  /// repeated (one per round); 0: keep every observation.
  double outlier_threshold_mm = 0.0;
  int max_iterations = 100;  ///< Levenberg-Marquardt iterations at most
};

/// The calibration and how well it fits its own data.
struct UsPointerResult {
  bool ok = false;
  std::string error;
  Iso3 marker_image = Iso3::Identity();  ///< T_marker_image [mm]
  double sx_mm_px = 0.0;                 ///< lateral pixel spacing [mm/px]
  double sy_mm_px = 0.0;                 ///< axial pixel spacing of the displayed image [mm/px]
  double sz_mm_px = 0.0;                 ///< elevation spacing [mm/px]; 0 for 2D images
  double axial_factor = 1.0;             ///< k = c_medium / c_scanner that was applied to depth
  /// Reprojection error: |T_marker_image q_i - T_ref_marker_i^-1 p_tip_ref_i| [mm] over the
  /// observations kept.
  double rms_mm = 0.0;
  double mean_mm = 0.0;
  double max_mm = 0.0;
  std::vector<double> residuals_mm;   ///< per input observation (dropped ones included) [mm]
  std::vector<std::size_t> outliers;  ///< indices of the observations dropped
  std::size_t points = 0;             ///< observations kept in the final fit
  /// RMS of the residual along the image axes (lateral, axial, elevation) [mm]: the
  /// "standard deviation of probe position" of §3.5.3, where the elevation one dominates.
  Eigen::Vector3d residual_rms_image_mm = Eigen::Vector3d::Zero();
  /// Precision of the estimate from the fit: sigma^2 (J^T J)^-1 with sigma^2 = SSR / (3n - p).
  double rotation_sd_deg = 0.0;    ///< sqrt of the rotation-vector covariance's trace [deg]
  double translation_sd_mm = 0.0;  ///< sqrt of the image origin covariance's trace [mm]
  Eigen::Vector3d scale_sd_percent = Eigen::Vector3d::Zero();  ///< sx, sy, sz [% of value]
  int iterations = 0;  ///< Levenberg-Marquardt iterations of the final fit
};

/// Calibrate from B-mode images: tip_ref_mm[i] the tracked tip in the tracker frame [mm],
/// ref_marker[i] = T_ref_marker (the probe marker's pose), pixels[i] = (u, v) [px] as in the
/// image frame above. At least 4 observations whose pixels do not lie on a line. The probe may
/// stay fixed throughout (the report's protocol); only the tip has to move over the image.
UsPointerResult calibrate_us_pointer(std::span<const Eigen::Vector3d> tip_ref_mm,
                                     std::span<const Iso3> ref_marker,
                                     std::span<const Eigen::Vector2d> pixels,
                                     const UsPointerOptions& options);

/// The same for a 3D volume: voxels[i] = (u, v, w) [px]; estimates sx, sy, sz. At least 5
/// observations whose voxels are not coplanar.
UsPointerResult calibrate_us_pointer_volume(std::span<const Eigen::Vector3d> tip_ref_mm,
                                            std::span<const Iso3> ref_marker,
                                            std::span<const Eigen::Vector3d> voxels,
                                            const UsPointerOptions& options);

/// A pixel (u, v, w) [px] in the image frame [mm] under a calibration (its scales and k).
Eigen::Vector3d us_pixel_to_image_mm(const UsPointerResult& cal, const Eigen::Vector3d& pixel);

/// A pixel mapped to the tracker frame: T_ref_marker * T_marker_image * q [mm].
Eigen::Vector3d us_pixel_to_ref_mm(const UsPointerResult& cal, const Iso3& ref_marker,
                                   const Eigen::Vector3d& pixel);

/// Precision and accuracy as §3.5.3 reports them: one fixed point target (a cross-wire) imaged
/// from several probe poses and reconstructed in the tracker frame.
struct UsPointerAccuracy {
  bool ok = false;
  std::string error;
  std::vector<Eigen::Vector3d> points_ref_mm;  ///< the reconstructed target, one per pose [mm]
  Eigen::Vector3d centroid_ref_mm = Eigen::Vector3d::Zero();  ///< "mean of the points cloud"
  /// Per-axis sample standard deviation of the cloud (tracker axes) [mm]: §3.5.3's precision.
  Eigen::Vector3d sd_axes_mm = Eigen::Vector3d::Zero();
  double precision_mean_mm = 0.0;  ///< mean distance of the points from their centroid [mm]
  double precision_rms_mm = 0.0;   ///< RMS distance of the points from their centroid [mm]
  bool has_truth = false;          ///< a true position was given
  /// centroid - true position [mm]: §3.5.3's "mean of error" (its accuracy).
  Eigen::Vector3d mean_error_mm = Eigen::Vector3d::Zero();
  double accuracy_mm = 0.0;      ///< |mean_error_mm| [mm]
  double accuracy_rms_mm = 0.0;  ///< RMS distance of the single points from the truth [mm]
};

/// Reconstruct the target at pixels[i] seen with the probe at ref_marker[i] (held-out data,
/// at least 2 observations) and compare with true_ref_mm (e.g. the calibrated pointer's
/// reading of the target) when given.
UsPointerAccuracy evaluate_us_calibration(const UsPointerResult& cal,
                                          std::span<const Iso3> ref_marker,
                                          std::span<const Eigen::Vector3d> pixels,
                                          const std::optional<Eigen::Vector3d>& true_ref_mm);

}  // namespace sonoservo::host::calib
