// Workspace shapes in the robot base frame [mm] (pure logic, fixed capacity).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>

namespace sonoservo::fw {

enum class WorkspaceShape : std::uint8_t { kBox, kCylinder, kPolytope };

struct Workspace {
  static constexpr std::size_t kMaxPlanes = 32;
  WorkspaceShape shape = WorkspaceShape::kBox;
  /// kBox: axis-aligned, min and max corners.
  Eigen::Vector3d box_min_mm{-100.0, -100.0, -100.0};
  Eigen::Vector3d box_max_mm{100.0, 100.0, 100.0};
  /// kCylinder: axis along base z through `centre_mm` (x, y), radius, z range.
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();
  double radius_mm = 100.0;
  double z_min_mm = -100.0;
  double z_max_mm = 100.0;
  /// kPolytope: inside where n·p ≤ d for every plane (n need not be unit length).
  std::size_t n_planes = 0;
  std::array<Eigen::Vector3d, kMaxPlanes> normal{};
  std::array<double, kMaxPlanes> offset_mm{};
};

/// True when p lies inside (or on the boundary of) the workspace.
bool contains(const Workspace& w, const Eigen::Vector3d& p_mm);

/// Signed distance to the boundary [mm]: negative inside, positive outside (for a polytope,
/// the largest plane violation divided by the normal's length: exact inside, a lower bound
/// outside).
double signed_distance(const Workspace& w, const Eigen::Vector3d& p_mm);

}  // namespace sonoservo::fw
