// Geometry of the simulated servoing set-up (servoing paper Fig. 2a, §IV): where the scan head
// looks from, where the port is, and what the instrument's true pose is for a wrist position.
//
// Frames: R robot base (board units, mm), I image (tracking convention, docs/tracking.md:
// mm along the voxel axes, depth along `depth_axis`). The paper's image coordinates (x, y, z)
// with z the depth are the image point with lateral axes (depth_axis + 1) % 3 ← x,
// (depth_axis + 2) % 3 ← y and depth_axis ← z (the convention `sonoservo track accuracy` uses).
//
// The instrument is held by a passive gimbal at the wrist and passes through the spherical
// bearing (the port b_R), so its axis is the line from the wrist through the true port and its
// tip lies δ from the wrist along it (eq. 3 read backwards). Its roll about the shaft is free
// (a passive gimbal): the simulation holds it at θ relative to frame A.
//
// Pure logic, no allocation.
#pragma once

#include <Eigen/Geometry>

namespace sonoservo::world {

/// The paper's image location (x, y, z = depth) [mm] as an image point of this project.
Eigen::Vector3d image_point_from_paper(const Eigen::Vector3d& paper_xyz_mm, int depth_axis);
/// Inverse of image_point_from_paper.
Eigen::Vector3d paper_from_image_point(const Eigen::Vector3d& image_mm, int depth_axis);

/// True instrument for a wrist position: the axis from the wrist through the port.
struct InstrumentState {
  bool ok = false;                                   ///< false: the wrist is at the port
  Eigen::Vector3d tip_mm = Eigen::Vector3d::Zero();  ///< robot frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   ///< unit, wrist → tip
};
InstrumentState instrument_from_wrist(const Eigen::Vector3d& wrist_mm,
                                      const Eigen::Vector3d& port_mm, double length_mm);

/// Places the image so that the instrument at `home` (tip, axis in R) shows at `home_image_mm`
/// with its axis `pitch_rad` below the probe face, pointing along minus the image's second
/// lateral axis ((depth_axis + 2) % 3: the shaft enters from that axis's far side). Returns
/// T_r_i (image frame in the robot frame).
Eigen::Isometry3d place_image(const InstrumentState& home, const Eigen::Vector3d& home_image_mm,
                              double pitch_rad, int depth_axis);

/// `T` turned by `rotation_deg` about a fixed axis and moved by `translation_mm` (a
/// calibration error of that size, deterministic direction).
Eigen::Isometry3d perturb(const Eigen::Isometry3d& T, double rotation_deg,
                          const Eigen::Vector3d& translation_mm);

}  // namespace sonoservo::world
