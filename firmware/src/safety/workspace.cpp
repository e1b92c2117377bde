// Workspace shapes (see workspace.hpp). Fail closed: a point that is not finite, or a workspace
// that cannot describe a region (a NaN parameter; a polytope with no planes, more planes than
// kMaxPlanes, or a plane whose normal is zero or not finite), contains nothing and is at +∞
// distance. Infinite bounds are allowed (an unbounded slab). Inverted boxes, negative radii and
// inverted z ranges need no special case: the formulas below already report every point outside.
#include "safety/workspace.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sonoservo::fw {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Signed distance of a box-like region given the per-axis signed distances d_i to its slabs
/// (d_i ≤ 0 inside slab i): outside, the length of the positive part; inside, the largest d_i.
template <int N>
double combine(const Eigen::Matrix<double, N, 1>& d) {
  const double outside = d.cwiseMax(0.0).norm();
  const double inside = std::min(d.maxCoeff(), 0.0);
  return outside + inside;
}

double box_distance(const Workspace& w, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = (w.box_min_mm - p).cwiseMax(p - w.box_max_mm);
  return combine<3>(d);
}

double cylinder_distance(const Workspace& w, const Eigen::Vector3d& p) {
  const double radial = std::hypot(p.x() - w.centre_mm.x(), p.y() - w.centre_mm.y());
  const Eigen::Vector2d d{radial - w.radius_mm, std::max(w.z_min_mm - p.z(), p.z() - w.z_max_mm)};
  return combine<2>(d);
}

bool box_valid(const Workspace& w) {
  return !w.box_min_mm.hasNaN() && !w.box_max_mm.hasNaN();
}

bool cylinder_valid(const Workspace& w) {
  return std::isfinite(w.centre_mm.x()) && std::isfinite(w.centre_mm.y()) &&
         !std::isnan(w.radius_mm) && !std::isnan(w.z_min_mm) && !std::isnan(w.z_max_mm);
}

bool polytope_valid(const Workspace& w) {
  if (w.n_planes == 0 || w.n_planes > Workspace::kMaxPlanes) return false;
  for (std::size_t i = 0; i < w.n_planes; ++i) {
    const double n = w.normal[i].norm();
    if (!std::isfinite(n) || !(n > 0.0) || !std::isfinite(w.offset_mm[i])) return false;
  }
  return true;
}

/// Largest plane violation (n·p − d)/‖n‖; caller checked polytope_valid.
double polytope_distance(const Workspace& w, const Eigen::Vector3d& p) {
  double worst = -kInf;
  for (std::size_t i = 0; i < w.n_planes; ++i) {
    worst = std::max(worst, (w.normal[i].dot(p) - w.offset_mm[i]) / w.normal[i].norm());
  }
  return worst;
}

}  // namespace

bool contains(const Workspace& w, const Eigen::Vector3d& p_mm) {
  if (!p_mm.allFinite()) return false;
  switch (w.shape) {
    case WorkspaceShape::kBox:
      return box_valid(w) && (p_mm.array() >= w.box_min_mm.array()).all() &&
             (p_mm.array() <= w.box_max_mm.array()).all();
    case WorkspaceShape::kCylinder:
      return cylinder_valid(w) && cylinder_distance(w, p_mm) <= 0.0;
    case WorkspaceShape::kPolytope:
      if (!polytope_valid(w)) return false;
      for (std::size_t i = 0; i < w.n_planes; ++i) {
        if (!(w.normal[i].dot(p_mm) <= w.offset_mm[i])) return false;
      }
      return true;
  }
  return false;
}

double signed_distance(const Workspace& w, const Eigen::Vector3d& p_mm) {
  if (!p_mm.allFinite()) return kInf;
  double d = kInf;
  switch (w.shape) {
    case WorkspaceShape::kBox:
      d = box_valid(w) ? box_distance(w, p_mm) : kInf;
      break;
    case WorkspaceShape::kCylinder:
      d = cylinder_valid(w) ? cylinder_distance(w, p_mm) : kInf;
      break;
    case WorkspaceShape::kPolytope:
      d = polytope_valid(w) ? polytope_distance(w, p_mm) : kInf;
      break;
  }
  return std::isnan(d) ? kInf : d;
}

}  // namespace sonoservo::fw
