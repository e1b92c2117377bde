#include "motion/port_projection.hpp"

#include <cmath>

namespace sonoservo::fw {
namespace {

bool geometry_valid(const PortGeometry& g) {
  return g.port_mm.allFinite() && std::isfinite(g.instrument_length_mm) &&
         g.instrument_length_mm >= 0.0 && std::isfinite(g.min_port_distance_mm) &&
         g.min_port_distance_mm >= 0.0;
}

}  // namespace

PortStatus wrist_from_tip(const PortGeometry& g, const Eigen::Vector3d& tip_mm,
                          Eigen::Vector3d& wrist_mm) {
  if (!geometry_valid(g) || !tip_mm.allFinite()) return PortStatus::kInvalidInput;
  const Eigen::Vector3d from_port = tip_mm - g.port_mm;
  const double r = from_port.norm();
  if (!(r > g.min_port_distance_mm)) return PortStatus::kDegenerate;
  wrist_mm = tip_mm + (g.instrument_length_mm / r) * from_port;
  return PortStatus::kOk;
}

PortStatus tip_from_wrist(const PortGeometry& g, const Eigen::Vector3d& wrist_mm,
                          Eigen::Vector3d& tip_mm) {
  if (!geometry_valid(g) || !wrist_mm.allFinite()) return PortStatus::kInvalidInput;
  const Eigen::Vector3d from_port = wrist_mm - g.port_mm;
  const double r = from_port.norm();
  // The tip is at distance r − δ from the port; refuse when that is below the epsilon.
  if (!(r - g.instrument_length_mm > g.min_port_distance_mm)) return PortStatus::kDegenerate;
  tip_mm = wrist_mm - (g.instrument_length_mm / r) * from_port;
  return PortStatus::kOk;
}

}  // namespace sonoservo::fw
