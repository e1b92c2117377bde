// Robot-world / hand-eye calibration AX = YB (docs/calibration.md): two unknown rigid transforms
// from paired absolute poses, A_i X = Y B_i for every pose i.
//
// For the 3D-ultrasound servoing paper's marker-to-wrist calibration (seed 000, eq. 1,
// T_R^I = T_R^W T_W^M T_M^I, rearranged T_R^W T_W^M = T_R^I T_I^M):
//   A_i = T_robot_wrist[i]  (T_R^W, the wrist in the robot base frame, from the joint encoders)
//   X   = T_wrist_marker    (T_W^M, unknown, fixed: the instrument marker frame on the wrist)
//   Y   = T_robot_image     (T_R^I, unknown, fixed: the image-to-robot registration)
//   B_i = T_image_marker[i] (T_I^M, the instrument marker frame measured in the image)
// Convention: T_b_a maps points in frame a into frame b; mm and rad unless a name says _deg.
// Pure: Eigen only; errors come back in the result, nothing throws.
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <string>

#include "calib/rigid.hpp"

namespace sonoservo::host::calib {

/// Tuning for robot_world(). The sigmas weight the rotation against the translation residual
/// in the nonlinear refinement (the noise of one measured pose B_i).
struct RobotWorldOptions {
  double rotation_sigma_deg = 0.15;    ///< RMS rotation noise of B_i [deg] (3D angle)
  double translation_sigma_mm = 0.23;  ///< RMS position noise of B_i [mm] (3D)
  double min_motion_deg = 2.0;         ///< relative rotations below this do not count for axes
  double min_axis_spread_deg = 5.0;    ///< below this the rotation axes count as parallel
  int max_iterations = 50;             ///< Levenberg–Marquardt iterations (bounded)
  bool refine = true;                  ///< false: the Shah 2013 closed form only
};

/// The result of robot_world(). On ok == false only `error` is meaningful.
struct RobotWorldResult {
  bool ok = false;
  std::string error;
  Iso3 x = Iso3::Identity();             ///< the unknown on the right of A
  Iso3 y = Iso3::Identity();             ///< the unknown on the left of B
  double rotation_residual_deg = 0.0;    ///< RMS over poses of angle(A_i X, Y B_i) [deg]
  double translation_residual_mm = 0.0;  ///< RMS over poses of |t(A_i X) - t(Y B_i)| [mm]
  std::size_t poses = 0;                 ///< number of pose pairs used
  double axis_spread_deg = 0.0;          ///< spread of the relative rotation axes of A [deg]
};

/// Solves A_i X = Y B_i: Shah 2013 closed form (Kronecker-product null space for the rotations,
/// then linear least squares for the translations), then Levenberg–Marquardt on the residual
/// (Y B_i)^-1 (A_i X) over all poses (weighted by the option sigmas). Needs >= 3 poses whose
/// relative motions A_i^-1 A_j rotate about at least two different axes.
RobotWorldResult robot_world(std::span<const Iso3> a, std::span<const Iso3> b,
                             const RobotWorldOptions& options = {});

/// The servoing paper's marker-to-wrist calibration (see the file comment): x = T_wrist_marker
/// (T_W^M), y = T_robot_image (T_R^I), from T_robot_wrist[i] and T_image_marker[i].
RobotWorldResult marker_to_wrist(std::span<const Iso3> robot_wrist,
                                 std::span<const Iso3> image_marker,
                                 const RobotWorldOptions& options = {});

namespace detail {

/// Spread [deg] of a set of rotation axes (sign-free): 2 atan(sqrt(l2 / l1)) of the eigenvalues
/// l1 >= l2 of their scatter matrix; 0 = all parallel, 90 = two perpendicular axes in equal
/// number. Rotations under min_angle_rad are skipped; `used` gets how many counted.
double axis_spread_deg(std::span<const Eigen::Matrix3d> rotations, double min_angle_rad,
                       std::size_t& used);

/// Residual of pose i at (X, Y): a transform that is the identity when pose i fits exactly.
using PoseResidual = std::function<Iso3(std::size_t i, const Iso3& x, const Iso3& y)>;

/// Levenberg–Marquardt over (X, Y) (right perturbations R <- R exp(w), t <- t + v; numeric
/// forward-difference Jacobian) minimising sum_i |log R(E_i)|^2 / s_r^2 + |t(E_i)|^2 / s_t^2
/// with E_i = residual(i, X, Y). Updates x and y in place; returns the final cost.
double refine_xy(Iso3& x, Iso3& y, std::size_t n, const PoseResidual& residual, double sigma_rad,
                 double sigma_mm, int max_iterations);

}  // namespace detail

}  // namespace sonoservo::host::calib
