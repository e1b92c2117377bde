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
// Pure logic, deterministic for a seed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "board/board.hpp"

namespace sonoservo::world {

struct FollowingOptions {
  double duration_s = 30.0;
  double settle_s = 3.0;               ///< statistics start after this
  double tracker_rate_hz = 20.0;       ///< MicronTracker Hx40 frame rate (about 15–20 Hz)
  double tracker_point_rms_mm = 0.23;  ///< its point accuracy (report §3.2)
  double marker_size_mm = 40.0;        ///< four points on a square of this side
  double latency_s = 0.015;            ///< frame taken → GOAL at the controller
  double speed_mm_s = 10.0;            ///< the technician's probe speed (peak)
  double amplitude_mm = 30.0;          ///< of the scan pattern on the phantom
  double phantom_diameter_mm = 100.0;
  // Calibration errors (rotation deg, translation mm), from docs/calibration.md's figures.
  double hand_eye_deg = 0.05;
  double hand_eye_mm = 0.25;
  double us_calibration_mm = 0.36;
  double mock_probe_mm = 0.3;
  bool predict = true;   ///< lead the goal by the filtered probe velocity × (latency + lead_s)
  double lead_s = 0.15;  ///< the controller's path lag behind a moving goal
  double filter_alpha = 0.35;  ///< α-β filter on the goal position
  double filter_beta = 0.05;
  double occlude_from_s = -1.0;  ///< the marker is hidden in [from, to) (−1: never)
  double occlude_to_s = -1.0;
  std::uint64_t seed = 1;
};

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
  std::vector<FollowingSample> log;      ///< every 10 ms
};

/// Runs the experiment on a board with simulation parameters (the 5-DOF arm: boards/arm5.yaml).
FollowingResult run_following(const fw::Board& board, const FollowingOptions& opt);

}  // namespace sonoservo::world
