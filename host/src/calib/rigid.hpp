// Rigid-transform helpers shared by the calibration algorithms (docs/calibration.md).
// Convention: T_b_a maps a point expressed in frame a into frame b (p_b = T_b_a * p_a);
// lengths in mm, angles in rad unless a name says _deg. Pure: Eigen only.
#pragma once

#include <Eigen/Geometry>

namespace sonoservo::host::calib {

using Iso3 = Eigen::Isometry3d;

/// Rotation vector (axis × angle [rad], angle in [0, π]) of a rotation matrix.
Eigen::Vector3d log_so3(const Eigen::Matrix3d& r);
/// Rotation matrix of a rotation vector (axis × angle [rad]).
Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w);
/// The angle [rad] of r_a^T r_b: how far apart two rotations are.
double rotation_distance(const Eigen::Matrix3d& r_a, const Eigen::Matrix3d& r_b);
/// The nearest rotation (Frobenius norm) to m, with det = +1 (SVD projection).
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m);
/// An isometry from a rotation and a translation [mm].
Iso3 make_iso(const Eigen::Matrix3d& r, const Eigen::Vector3d& t_mm);
/// The skew-symmetric matrix [v]× with [v]× u = v × u.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

}  // namespace sonoservo::host::calib
