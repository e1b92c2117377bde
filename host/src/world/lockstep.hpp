// The servoing paper's system on one simulated clock (docs/experiments.md): the real controller
// (fw::JointController on simulated joints, 1 kHz), a simulated 3D ultrasound scanner imaging
// the instrument at the robot's true pose, the real tracker (detect::Detector + PoseFilter), the
// servo policy and the online port estimate, stepped together.
//
// The paper's three asynchronous loops are kept as rates and delays: the scanner produces a
// volume every 1/volume_rate_hz; the analysis takes the newest volume every `analyse_every`
// volumes (what a latest-value handoff does when analysis is slower), and its GOAL reaches the
// controller `analysis_latency_s + link_delay_s` after the volume was taken. Volumes the
// analysis would have dropped are not rendered: the result is the same and the run is faster.
//
// Truth and model differ where a real set-up does: the controller's board may carry a wrong
// port (`port_error_mm`), the registration T_R^I the host uses may be off by a rotation and a
// translation; the instrument always passes through the true port.
//
// Deterministic for a seed. Pure logic: no clock, no OS headers. Allocates at init() and when
// appending to the sample log (reserve with `expected_duration_s`).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "board/board.hpp"
#include "world/servo_policy.hpp"

namespace sonoservo::world {

struct WorldOptions {
  int depth_axis = 1;
  Eigen::Vector3d home_image_paper_mm{48.0, 50.0, 85.0};  ///< where the home tip shows (x, y, z)
  double pitch_deg = 30.0;  ///< instrument at home: angle below the probe face
  double theta_rad = 1.2;   ///< instrument roll in frame A (passive gimbal: held)
  double volume_rate_hz = 25.0;
  int analyse_every = 1;              ///< analysis uses every k-th volume
  double analysis_latency_s = 0.004;  ///< volume taken → GOAL sent (tracking ≈ 2.5 ms)
  double link_delay_s = 0.0003;       ///< GOAL sent → controller
  double noise = 1.0;                 ///< scanner's random parts (1: the simulator's default)
  int subrays = 1;                    ///< partial-volume sub-rays (3: the simulator's default)
  /// Region of interest [voxels per side] rendered and analysed around the last tracked marker
  /// (as an ROI tracker would); 0, or no tracked pose yet: the whole image.
  int roi_voxels = 88;
  // Calibration errors.
  Eigen::Vector3d port_error_mm = Eigen::Vector3d::Zero();  ///< controller's port − true port
  double registration_rotation_deg = 0.2;
  Eigen::Vector3d registration_translation_mm{0.3, -0.3, 0.2};
  // Host policy.
  ServoOptions servo;
  bool online_port = false;        ///< estimate the port from the shaft lines, send SET_PORT
  double port_forgetting = 0.999;  ///< per analysed volume
  double port_update_period_s = 1.0;
  int port_min_lines = 25;
  double port_max_sigma_mm = 0.5;  ///< send only when the estimate's σ (largest axis) is below
  std::uint64_t seed = 1;
  double expected_duration_s = 60.0;  ///< sample log reservation
};

/// One analysed volume.
struct Sample {
  double t_s = 0.0;
  Eigen::Vector3d true_tip_image = Eigen::Vector3d::Zero();
  Eigen::Vector3d tracked_tip_image = Eigen::Vector3d::Zero();
  bool tracked = false;
  Eigen::Vector3d target_image = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_robot = Eigen::Vector3d::Zero();
  bool goal_valid = false;
  double true_error_mm = 0.0;       ///< ‖true tip − target‖ in the image
  double model_tip_error_mm = 0.0;  ///< ‖controller's tip − true tip‖ (robot frame)
  double port_error_mm = 0.0;       ///< ‖controller's port − true port‖
  std::uint8_t mode = 0;            ///< protocol::Mode
};

struct WorldCounters {
  std::uint64_t cycles = 0;
  std::uint64_t volumes = 0;  ///< rendered (= analysed)
  std::uint64_t tracked = 0;  ///< with a trusted pose
  std::uint64_t goals = 0;    ///< sent (valid or not)
  std::uint64_t goals_refused = 0;
  std::uint8_t last_refusal = 0;  ///< protocol::Reason of the last refused GOAL or command
  std::uint64_t port_updates = 0;
};

class LockstepWorld {
 public:
  LockstepWorld();
  ~LockstepWorld();
  LockstepWorld(const LockstepWorld&) = delete;
  LockstepWorld& operator=(const LockstepWorld&) = delete;

  /// Builds everything for `board` (a port robot with a simulation), powers it up, homes it
  /// and starts following. False with a sentence when any of it fails.
  bool init(const fw::Board& board, const WorldOptions& opt, std::string& error);

  /// New target in image coordinates [mm].
  void set_target(const Eigen::Vector3d& image_mm);
  /// Turns the instrument about its shaft (the next volumes show it at θ).
  void set_theta(double theta_rad);
  /// Hides the marker and shaft from the scanner (out of the image, shadowed).
  void set_instrument_visible(bool visible);
  void set_speed(double speed_mm_s);
  /// Advances by `seconds` of simulated time.
  void run_for(double seconds);

  [[nodiscard]] double time_s() const;
  [[nodiscard]] const std::vector<Sample>& samples() const;
  [[nodiscard]] const WorldCounters& counters() const;
  /// True instrument tip now, in image coordinates [mm].
  [[nodiscard]] Eigen::Vector3d true_tip_image() const;
  /// The controller's port (after online updates) and the true one, robot frame [mm].
  [[nodiscard]] Eigen::Vector3d controller_port() const;
  [[nodiscard]] Eigen::Vector3d true_port() const;
  /// Latest online estimate (valid once enough lines were seen).
  [[nodiscard]] bool port_estimate(Eigen::Vector3d& port_mm) const;
  [[nodiscard]] std::uint8_t mode() const;
  [[nodiscard]] std::uint32_t faults() const;
  /// The image placement: true and as calibrated.
  [[nodiscard]] const Eigen::Isometry3d& T_r_i_true() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sonoservo::world
