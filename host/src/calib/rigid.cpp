#include "calib/rigid.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace sonoservo::host::calib {

Eigen::Vector3d log_so3(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(nearest_rotation(r));
  return aa.axis() * aa.angle();
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity() + skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

double rotation_distance(const Eigen::Matrix3d& r_a, const Eigen::Matrix3d& r_b) {
  // atan2 of sin and cos of the angle: exact near 0 and near pi, where acos of the trace alone
  // loses half the digits (about 3e-8 rad for equal rotations).
  const Eigen::Matrix3d d = r_a.transpose() * r_b;
  const double s =
      0.5 * Eigen::Vector3d(d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1)).norm();
  const double c = 0.5 * (d.trace() - 1.0);
  return std::atan2(s, c);
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& m) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

Iso3 make_iso(const Eigen::Matrix3d& r, const Eigen::Vector3d& t_mm) {
  Iso3 t = Iso3::Identity();
  t.linear() = r;
  t.translation() = t_mm;
  return t;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

}  // namespace sonoservo::host::calib
