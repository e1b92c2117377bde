#include "calib/mock_probe.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sonoservo::host::calib {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

}  // namespace

ThreePointFrame three_point_frame(const Eigen::Vector3d& origin, const Eigen::Vector3d& on_x,
                                  const Eigen::Vector3d& on_y, const ThreePointOptions& options) {
  ThreePointFrame f;
  if (!origin.allFinite() || !on_x.allFinite() || !on_y.allFinite()) {
    f.error = "three-point frame: a touched point is not finite";
    return f;
  }
  const Eigen::Vector3d ex = on_x - origin;
  const Eigen::Vector3d ey = on_y - origin;
  f.x_length_mm = ex.norm();
  f.y_length_mm = ey.norm();
  if (f.x_length_mm < options.min_length_mm) {
    f.error = "three-point frame: the +x point lies " + fmt(f.x_length_mm) +
              " mm from the origin; touch a point at least " + fmt(options.min_length_mm) +
              " mm away along +x";
    return f;
  }
  if (f.y_length_mm < options.min_length_mm) {
    f.error = "three-point frame: the +y point lies " + fmt(f.y_length_mm) +
              " mm from the origin; touch a point at least " + fmt(options.min_length_mm) +
              " mm away along +y";
    return f;
  }
  if ((on_y - on_x).norm() < options.min_length_mm) {
    f.error = "three-point frame: the +x and +y points coincide; touch two different points";
    return f;
  }
  const double c = std::clamp(ex.dot(ey) / (f.x_length_mm * f.y_length_mm), -1.0, 1.0);
  const double angle_deg = std::acos(c) / kDeg;
  if (angle_deg < options.min_angle_deg || angle_deg > 180.0 - options.min_angle_deg) {
    f.error = "three-point frame: the three points are nearly collinear (the arms meet at " +
              fmt(angle_deg) + " deg); touch a +y point well off the x axis";
    return f;
  }
  f.orthogonality_error_deg = std::abs(90.0 - angle_deg);
  const Eigen::Vector3d x = ex / f.x_length_mm;
  const Eigen::Vector3d z = x.cross(ey).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  f.frame_ref = make_iso(r, origin);
  f.ok = true;
  return f;
}

}  // namespace sonoservo::host::calib
