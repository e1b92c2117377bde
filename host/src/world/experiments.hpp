// The servoing paper's experiments (§IV) on the lock-step world (docs/experiments.md), with
// the figures the paper reports beside them in docs/results.md.
//
//   table1    five image locations: mean steady-state error, standard deviation x, y, z, |σ|
//   rotation  one location, the instrument turned about its shaft over the full turn (Fig. 8)
//   velocity  (40, 50, 50) → (40, 50, 90) at several speeds: overshoot, settling (Fig. 9)
//   port      the controller's port 5 mm off: the paper's absolute mapping, the closed loop,
//             and the closed loop with the online port estimate
//
// Positions are the paper's image coordinates (x, y, z = depth) [mm]. Steady-state statistics
// use the true tip (the simulator knows it) after `settle_s`; the tracked tip's standard
// deviation (what the paper could measure) is given beside it.
//
// Pure logic (the world's): deterministic for a seed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "board/board.hpp"
#include "world/lockstep.hpp"

namespace sonoservo::world {

struct ExperimentOptions {
  WorldOptions world;
  double settle_s = 6.0;  ///< after a new target, before statistics start
  double hold_s = 8.0;    ///< statistics window
  std::vector<double> speeds_mm_s{1.0, 3.0, 5.0, 10.0};
  /// Velocity experiment: > 0 repeats each speed with waypoints this far apart on the straight
  /// image path (the paper's waypoints, ServoOptions::waypoint_spacing_mm).
  double waypoints_mm = 0.0;
  int rotation_steps = 12;      ///< angles over the full turn
  double port_error_mm = 5.0;   ///< port experiment: controller's port off by this (along x)
  double port_motion_s = 20.0;  ///< port experiment: motion before the estimate is judged
};

/// Steady-state statistics at one target.
struct HoldStats {
  Eigen::Vector3d target_paper = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_error_paper = Eigen::Vector3d::Zero();  ///< true tip − target (x, y, z)
  double mean_error_mm = 0.0;      ///< ‖mean of (true tip − target)‖: the steady bias
  double mean_abs_error_mm = 0.0;  ///< mean over samples of ‖true tip − target‖
  Eigen::Vector3d sd_paper = Eigen::Vector3d::Zero();          ///< σ of the true tip (x, y, z)
  double sd_magnitude_mm = 0.0;                                ///< ‖σ‖
  Eigen::Vector3d sd_tracked_paper = Eigen::Vector3d::Zero();  ///< σ of the tracked tip
  double sd_tracked_magnitude_mm = 0.0;
  std::size_t samples = 0;
  std::size_t tracked = 0;
  double theta_deg = 0.0;  ///< rotation experiment: the instrument's roll
};

/// One traversal of the velocity experiment.
struct Traverse {
  double speed_mm_s = 0.0;
  double waypoint_spacing_mm = 0.0;  ///< 0: straight to the target
  double overshoot_mm = 0.0;  ///< largest true-tip excursion past the target along the motion
  /// Largest excursion past where the tip came to rest (its last second): the dynamic part.
  double overshoot_past_rest_mm = 0.0;
  double settling_s = 0.0;  ///< from the start until within 1 mm of the target for good
  double rise_s = 0.0;      ///< until 90 % of the way
  double final_error_mm = 0.0;
  double max_lateral_mm = 0.0;  ///< largest distance from the straight image path (x, y drift)
  std::vector<Sample> log;
};

/// One variant of the port experiment.
struct PortRun {
  std::string name;
  double final_error_mm = 0.0;  ///< mean true-tip error over the last hold window
  double port_error_start_mm = 0.0;
  double port_error_end_mm = 0.0;        ///< controller's port after the motion
  double port_estimate_error_mm = -1.0;  ///< online estimate's error at the end (−1: none)
  double model_tip_error_mm = 0.0;       ///< controller's own tip estimate vs the truth at the end
  std::vector<Sample> log;
};

struct ExperimentReport {
  std::string error;  ///< non-empty: the experiment could not run
  std::vector<HoldStats> holds;
  std::vector<Traverse> traverses;
  std::vector<PortRun> port_runs;
  std::vector<Sample> log;  ///< the whole run (table1, rotation)
};

/// The paper's Table 1 locations (x, y, z) [mm].
std::vector<Eigen::Vector3d> table1_locations();

ExperimentReport run_table1(const fw::Board& board, const ExperimentOptions& opt);
ExperimentReport run_rotation(const fw::Board& board, const ExperimentOptions& opt);
ExperimentReport run_velocity(const fw::Board& board, const ExperimentOptions& opt);
ExperimentReport run_port(const fw::Board& board, const ExperimentOptions& opt);

/// Fig. 9's figures of one traverse from `from_i` to `to_i` [mm, image frame]: `log` holds its
/// samples from the moment it was commanded at `t_start_s`; its last second is where the tip
/// came to rest. (Also used by the real-time run, on samples joined from the processes' logs.)
Traverse traverse_stats(std::span<const Sample> log, double t_start_s,
                        const Eigen::Vector3d& from_i, const Eigen::Vector3d& to_i);

/// Statistics of the samples in [t0, t1) [s] against their target.
HoldStats hold_stats(const std::vector<Sample>& log, double t0_s, double t1_s, int depth_axis);

}  // namespace sonoservo::world
