// Port projection of the servoing paper, eq. 3 (pure logic, no allocation).
//
//   p_W = p_R + δ · (p_R − b_R) / ‖p_R − b_R‖                                         (eq. 3)
//
// p_R is the tip target and b_R the port (incision) location, both in the robot base frame
// [mm]; δ is the instrument length [mm]; p_W is the goal for the robot wrist.
//
// Geometry exactly as eq. 3 is written: p_W lies on the ray that starts at the port and passes
// through the target, *beyond* the target, at distance δ from it:
//
//     b_R ──────────── p_R ──── δ ──── p_W          ‖p_W − b_R‖ = ‖p_R − b_R‖ + δ
//
// so port, tip and wrist are collinear and the tip lies between port and wrist. (A fulcrum that
// the instrument passes through would instead put the port between tip and wrist; this module
// implements the equation as published and leaves that choice to the caller.)
//
// The inverse consistent with eq. 3 follows from p_W − b_R = (p_R − b_R)(1 + δ/‖p_R − b_R‖):
// p_W − b_R points the same way as p_R − b_R, hence
//
//   p_R = p_W − δ · (p_W − b_R) / ‖p_W − b_R‖,   defined when ‖p_W − b_R‖ > δ.
//
// Both directions refuse degenerate input rather than return a made-up direction: a target
// within `min_port_distance_mm` of the port (the direction p_R − b_R is undefined there), or a
// wrist within δ + `min_port_distance_mm` of the port (its tip would be at or behind the port).
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace sonoservo::fw {

struct PortGeometry {
  Eigen::Vector3d port_mm = Eigen::Vector3d::Zero();  ///< b_R, robot base frame
  double instrument_length_mm = 0.0;                  ///< δ ≥ 0
  /// Smallest accepted tip-to-port distance ‖p_R − b_R‖ [mm].
  double min_port_distance_mm = 1e-3;
};

enum class PortStatus : std::uint8_t {
  kOk,
  kDegenerate,    ///< target at the port (or wrist that maps to a tip at/behind the port)
  kInvalidInput,  ///< non-finite value, negative length or negative epsilon
};

/// Eq. 3: wrist goal for the tip target `tip_mm`. `wrist_mm` is written only on kOk.
PortStatus wrist_from_tip(const PortGeometry& g, const Eigen::Vector3d& tip_mm,
                          Eigen::Vector3d& wrist_mm);

/// Inverse of eq. 3: tip position for the wrist position `wrist_mm`. `tip_mm` is written only
/// on kOk. wrist_from_tip(tip_from_wrist(w)) == w up to rounding, and vice versa.
PortStatus tip_from_wrist(const PortGeometry& g, const Eigen::Vector3d& wrist_mm,
                          Eigen::Vector3d& tip_mm);

}  // namespace sonoservo::fw
