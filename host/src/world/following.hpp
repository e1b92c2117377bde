// Probe following (the following report, seed 001 §3.7) on one simulated clock: a robot-held
// probe follows a freehand probe across a cylindrical phantom, from an optical tracker mounted
// on the robot's end effector (eye-in-hand), through the report's chain
//   T_GOAL = T_BE · T_ET · T_MARKER · T_MF · T_FR · T_EG⁻¹,   T_EG⁻¹ = T_TR⁻¹ · T_ET⁻¹
// T_BE from the robot's measured joints at the tracker frame's time, T_ET the hand-eye
// calibration, T_MARKER the tracker's measurement, T_MF the freehand probe's ultrasound
// calibration, T_FR the phantom (the robot probe faces the freehand one across its diameter),
// T_TR the mock-probe calibration. Every calibration carries an error; the tracker measures four
// marker points with the MicronTracker's 0.23 mm RMS and the pose is fitted to them
// (calib::register_points), and it sees only markers inside its field of measurement.
//
// The controller is position-only: on the 5-DOF board the goal is the translation of T_GOAL and
// the probe's roll about its axis is not controlled (said in the output). A marker outside the
// field of measurement, or occluded, gives GOALs with target invalid: the robot holds.
//
// With FollowingOptions::bmode both probes image the phantom's wires (world/bmode_align.hpp) at
// the image rate, and the aligner's correction is added to every goal, in the goal frame.
//
// Pure logic, deterministic for a seed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "board/board.hpp"
#include "world/probe_follow.hpp"

namespace sonoservo::world {

struct FollowingSample {
  double t_s = 0.0;
  Eigen::Vector3d desired_mm = Eigen::Vector3d::Zero();  ///< where the robot probe should be
  Eigen::Vector3d actual_mm = Eigen::Vector3d::Zero();   ///< where it is (true)
  bool visible = false;
};

struct FollowingResult {
  std::string error;  ///< non-empty: could not run
  double rms_mm = 0.0;
  double mean_mm = 0.0;
  double max_mm = 0.0;
  std::size_t frames = 0;
  std::size_t visible_frames = 0;
  std::uint64_t goals_refused = 0;
  double moved_while_occluded_mm = 0.0;  ///< robot motion during the occlusion (after 0.5 s)
  // EPT refinement (FollowingOptions::ept).
  bool ept_ok = false;
  std::string ept_error;                                        ///< why the scan failed
  Eigen::Vector3d ept_correction_mm = Eigen::Vector3d::Zero();  ///< robot base frame
  double ept_duration_s = 0.0;            ///< the technician held the probe still this long [s]
  std::size_t ept_scans = 0;              ///< scans the follower started (it saw the hold)
  std::vector<std::string> ept_failures;  ///< why each abandoned scan was abandoned, in order
  // B-mode alignment (FollowingOptions::bmode).
  std::size_t bmode_images = 0;      ///< image pairs taken while the aligner could run
  std::size_t bmode_used = 0;        ///< of them, those that updated the correction
  double bmode_dots_per_pair = 0.0;  ///< matched dots, mean over the pairs used
  /// The final correction, in the goal frame (≈ the robot probe's: x lateral, z along the beam).
  Eigen::Vector3d bmode_correction_mm = Eigen::Vector3d::Zero();
  /// Mean of actual − desired over the counted samples, in the robot probe's desired frame
  /// (x lateral, y elevation, z along the beam) [mm]: the bias the calibration errors leave.
  Eigen::Vector3d bias_mm = Eigen::Vector3d::Zero();
  std::vector<FollowingSample> log;  ///< every 10 ms
};

/// Runs the experiment on a board with simulation parameters (the 5-DOF arm: boards/arm5.yaml).
FollowingResult run_following(const fw::Board& board, const FollowingOptions& opt);

}  // namespace sonoservo::world
