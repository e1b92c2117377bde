// Probe following (the following report, seed 001 §3.7), the parts that both the lock-step run
// (world/following.hpp) and the real-time pair (`sonoservo sim world --scene following`,
// `sonoservo track follow`) use:
//
//   - the report's goal chain T_GOAL = T_BE · T_ET · T_MARKER · T_MF · T_FR · T_EG⁻¹, with its
//     fixed part read from a frame graph (docs/calibration.md's frame names);
//   - the α-β goal filter with a lead;
//   - the simulated scene: a freehand probe moved over a cylindrical phantom, the marker on its
//     handle, an optical tracker riding on the robot's end effector (eye-in-hand), and what it
//     measures (four marker points at the MicronTracker's 0.23 mm RMS, fitted to a pose).
//
// T_X_Y maps a point in frame Y into frame X; lengths mm, times s. Pure logic.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <random>
#include <string>

#include "world/bmode_align.hpp"
#include "world/ept_scan.hpp"

namespace sonoservo::host::calib {
class FrameGraph;
}

namespace sonoservo::world {

using Iso = Eigen::Isometry3d;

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
  /// EPT refinement (world/ept_scan.hpp): at ept_at_s the technician holds the probe still
  /// while the robot scans across its beam; the peak offsets correct every later goal.
  bool ept = false;
  double ept_at_s = 5.0;  ///< the scan starts here [s] (after the follower settled)
  EptOptions ept_scan;
  BeamOptions beam;
  /// B-mode image alignment (world/bmode_align.hpp): both probes image the phantom's wires; the
  /// images' disagreement, less the servo lag, corrects every later goal while scanning.
  bool bmode = false;
  BmodeOptions bmode_align;
  std::uint64_t seed = 1;
};

/// A pose from a position [mm] and an orientation (a kinematics ToolPose's parts).
inline Iso iso_of(const Eigen::Vector3d& position_mm, const Eigen::Quaterniond& orientation) {
  Iso T = Iso::Identity();
  T.linear() = orientation.toRotationMatrix();
  T.translation() = position_mm;
  return T;
}

/// The fixed part of the chain: T_ET (hand-eye) and T_M_G = T_MF · T_FR · T_EG⁻¹.
struct FollowChain {
  Iso T_E_T = Iso::Identity();  ///< EndEffector ← Tracker
  Iso T_M_G = Iso::Identity();  ///< FreehandMarker ← EndEffectorGoal
  Iso T_F_R = Iso::Identity();  ///< FreehandProbe ← RobotProbeGoal (B-mode alignment's T_FR)
};

/// From the calibrations: T_ET (hand-eye), T_MF (freehand probe's ultrasound calibration),
/// T_FR (the wanted robot-probe pose relative to the freehand probe), T_TR (mock probe:
/// the robot probe in the tracker); T_EG = T_ET · T_TR.
FollowChain follow_chain(const Iso& T_E_T, const Iso& T_M_F, const Iso& T_F_R, const Iso& T_T_R);

/// From a frame graph with the edges Tracker→EndEffector, FreehandProbe→FreehandMarker,
/// RobotProbeGoal→FreehandProbe and RobotProbe→Tracker. False with a sentence naming the
/// missing link.
bool follow_chain_from_graph(const host::calib::FrameGraph& g, FollowChain& out,
                             std::string& error);

/// T_GOAL = T_BE · T_ET · T_MARKER · T_M_G: the end-effector pose that puts the robot probe
/// where it should be, for the end effector at T_B_E when the tracker measured T_T_M.
Iso goal_pose(const Iso& T_B_E, const FollowChain& chain, const Iso& T_T_M);

/// α-β (constant-velocity) filter on the goal position, leading it by the filtered velocity:
/// the tracker's orientation noise reaches the goal through the marker-to-probe and phantom
/// levers (about 185 mm here), and the robot lags a moving goal.
///
/// Irregular frames: the velocity gain β/dt assumes steady frames. Two frames a millisecond apart
/// (a tracker thread that was late and caught up) would turn 1 mm of noise into 50 mm/s, and
/// the lead would throw the goal centimetres ahead, out of the workspace. So the velocity update
/// uses max(dt, min_dt_s), and the velocity is clamped to max_speed_mm_s: a hand-held probe moves
/// slower than that, and the robot could not follow a faster goal anyway.
class GoalFilter {
 public:
  /// `min_dt_s` [s]: the shortest frame interval the velocity update trusts; `max_speed_mm_s`:
  /// the largest velocity estimate kept [mm/s].
  GoalFilter(double alpha, double beta, double lead_s, double min_dt_s = 0.02,
             double max_speed_mm_s = 100.0)
      : a_(alpha), b_(beta), lead_(lead_s), min_dt_(min_dt_s), max_speed_(max_speed_mm_s) {}
  /// One measurement `z` [mm], `dt_s` after the previous one; the led goal [mm].
  Eigen::Vector3d update(const Eigen::Vector3d& z, double dt_s);
  /// Forget the state (the marker was lost).
  void reset() { primed_ = false; }
  [[nodiscard]] const Eigen::Vector3d& velocity() const { return v_; }

 private:
  double a_;
  double b_;
  double lead_;
  double min_dt_;
  double max_speed_;
  bool primed_ = false;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
};

/// `to`, or the point `max_mm` from `from` towards it: GOALs that approach a far goal (the marker
/// seen again after the robot held) in steps the controller's goal-step limit accepts.
Eigen::Vector3d limit_step(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double max_mm);

/// The simulated set-up, built around the robot probe's start pose E0 (the board's tool point is
/// the robot probe's tip, so T_EG is T_ET · T_TR with T_TR = T_ET⁻¹).
struct FollowingScene {
  Iso T_B_E0 = Iso::Identity();  ///< robot probe at the start (the workspace view)
  Iso T_F_R = Iso::Identity();   ///< robot probe across the phantom's diameter from the freehand
  Iso T_F_M = Iso::Identity();   ///< marker on the freehand probe's handle
  Iso T_E_T = Iso::Identity();   ///< tracker on the end effector, looking at the marker
  Iso T_T_R = Iso::Identity();   ///< robot probe in the tracker
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();  ///< scan plane axes (across the probe)
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();
  double w_rad_s = 0.0;  ///< figure-of-eight angular rate
  double amplitude_mm = 0.0;
  std::array<Eigen::Vector3d, 4> marker_points{};  ///< in the marker frame

  /// Where the robot probe should be at t [s] (the freehand probe's scan, mirrored).
  [[nodiscard]] Iso desired(double t_s) const;
  /// The freehand marker in the tracker for the end effector at T_B_E (truth).
  [[nodiscard]] Iso marker_in_tracker(const Iso& T_B_E, double t_s) const;
  /// Inside the tracker's field of measurement (30° cone, 100–800 mm).
  [[nodiscard]] static bool in_view(const Iso& T_T_M);
};

FollowingScene make_following_scene(const Iso& T_B_E0, const FollowingOptions& opt);

/// What the bench calibrations of the scene say (errors of FollowingOptions' sizes).
struct FollowingCalibration {
  Iso T_E_T = Iso::Identity();
  Iso T_M_F = Iso::Identity();
  Iso T_F_R = Iso::Identity();
  Iso T_T_R = Iso::Identity();
};
FollowingCalibration estimated_calibration(const FollowingScene& scene,
                                           const FollowingOptions& opt);

/// The tracker's measurement of the true T_T_M: four noisy points (`point_rms_mm` 3-D RMS)
/// fitted to a pose. False when the fit fails.
bool measure_marker(const FollowingScene& scene, const Iso& T_T_M, double point_rms_mm,
                    std::mt19937_64& rng, Iso& measured);

}  // namespace sonoservo::world
