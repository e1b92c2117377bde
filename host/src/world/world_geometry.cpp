#include "world/world_geometry.hpp"

#include <cmath>
#include <numbers>

namespace sonoservo::world {

Eigen::Vector3d image_point_from_paper(const Eigen::Vector3d& p, int depth_axis) {
  Eigen::Vector3d out;
  out((depth_axis + 1) % 3) = p.x();
  out((depth_axis + 2) % 3) = p.y();
  out(depth_axis) = p.z();
  return out;
}

Eigen::Vector3d paper_from_image_point(const Eigen::Vector3d& q, int depth_axis) {
  return {q((depth_axis + 1) % 3), q((depth_axis + 2) % 3), q(depth_axis)};
}

InstrumentState instrument_from_wrist(const Eigen::Vector3d& wrist_mm,
                                      const Eigen::Vector3d& port_mm, double length_mm) {
  InstrumentState s;
  const Eigen::Vector3d d = port_mm - wrist_mm;
  const double n = d.norm();
  if (!(n > 1e-9) || !d.allFinite()) return s;
  s.axis = d / n;
  s.tip_mm = wrist_mm + length_mm * s.axis;
  s.ok = true;
  return s;
}

Eigen::Isometry3d place_image(const InstrumentState& home, const Eigen::Vector3d& home_image_mm,
                              double pitch_rad, int depth_axis) {
  const Eigen::Vector3d d = home.axis.normalized();
  // A direction across the shaft: robot x unless the shaft runs along it.
  Eigen::Vector3d across = Eigen::Vector3d::UnitX();
  if (std::abs(d.dot(across)) > 0.9) across = Eigen::Vector3d::UnitY();
  across = (across - d.dot(across) * d).normalized();
  const Eigen::Vector3d w = d.cross(across).normalized();  // ⟂ d, ⟂ across
  // Depth direction: pitch_rad from the face plane, so d·depth = sin(pitch).
  Eigen::Vector3d depth = std::sin(pitch_rad) * d + std::cos(pitch_rad) * w;
  depth.normalize();
  // In-face component of the shaft: along minus the second lateral axis, so the shaft comes in
  // from that axis's far side and the marker behind a tip at the paper's locations (y 30–70 mm)
  // stays inside the image.
  Eigen::Vector3d lat2 = -(d - d.dot(depth) * depth).normalized();
  Eigen::Vector3d lat1 = lat2.cross(depth);  // right-handed: lat1 × lat2 = depth
  Eigen::Matrix3d R;
  R.col(depth_axis) = depth;
  R.col((depth_axis + 1) % 3) = lat1;
  R.col((depth_axis + 2) % 3) = lat2;
  if (R.determinant() < 0.0) R.col((depth_axis + 1) % 3) = -lat1;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = home.tip_mm - R * home_image_mm;
  return T;
}

Eigen::Isometry3d perturb(const Eigen::Isometry3d& T, double rotation_deg,
                          const Eigen::Vector3d& translation_mm) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, 3.0).normalized();
  Eigen::Isometry3d out = T;
  out.linear() =
      Eigen::AngleAxisd(rotation_deg * std::numbers::pi / 180.0, axis).toRotationMatrix() *
      T.linear();
  out.translation() = T.translation() + translation_mm;
  return out;
}

}  // namespace sonoservo::world
