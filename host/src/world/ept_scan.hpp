// Energy-profile tracking (EPT), the following report's third alignment loop (seed 001 §3 and
// §3.10, Table 2), as a refinement step of probe following: while the technician holds the
// freehand probe still, the robot steps its probe across the freehand probe's beam along two
// axes (each there and back), records the energy it receives against where its encoders put it,
// and finds where it peaks
// (calib::find_peak, a Gaussian fit over the whole scan). The peak offsets are the correction
// of the tracker chain's residual lateral error (its calibration errors), applied to every later
// goal. The report measured the profile with a hydrophone and did not close this loop.
//
// Also the simulated beam: the received peak-to-peak amplitude falls as a Gaussian of the
// robot probe's distance from the freehand probe's beam axis, with the report's Table 2 figures
// (7.7 mV on the axis, about 4.5 mV at 4 mm: σ ≈ 3.9 mm) and a relative noise.
//
// Positions mm, times s, energies in the beam's units (mV). Pure logic.
#pragma once

#include <Eigen/Geometry>
#include <random>
#include <vector>

namespace sonoservo::world {

struct EptOptions {
  double range_mm = 4.0;  ///< scan from −range to +range (the report's ±4 mm)
  double step_mm = 1.0;   ///< (the report stepped 0.5 mm by hand)
  double dwell_s = 0.3;   ///< per step; readings in its second half are averaged
};

/// The scan's state machine: goal offsets out, energy readings in.
class EptScan {
 public:
  /// Scans along `axis_u`, then `axis_v` (robot base frame), around `origin_mm` (the goal when
  /// the scan starts).
  EptScan(const EptOptions& opt, const Eigen::Vector3d& axis_u, const Eigen::Vector3d& axis_v,
          const Eigen::Vector3d& origin_mm);
  /// The offset to add to the goal `t_s` after the scan started [mm].
  [[nodiscard]] Eigen::Vector3d offset(double t_s) const;
  /// One energy reading taken `t_s` after the scan started, with the probe tip where the
  /// robot's encoders put it then [mm, robot base frame].
  void add_reading(double t_s, double energy, const Eigen::Vector3d& tip_mm);
  /// The goal the follower computes now, before the scan's offset: the correction is taken
  /// against its mean over the scan (the origin is only where the scan is centred).
  void add_goal(const Eigen::Vector3d& goal_mm);
  /// Length of the whole scan [s].
  [[nodiscard]] double duration_s() const;
  [[nodiscard]] bool done(double t_s) const { return t_s >= duration_s(); }

  struct Result {
    bool ok = false;
    std::string error;
    /// Add to the follower's goals: peak_u·u + peak_v·v, against the mean goal.
    Eigen::Vector3d correction_mm = Eigen::Vector3d::Zero();
    double peak_u_mm = 0.0;
    double peak_v_mm = 0.0;
  };
  /// The peaks along both axes, relative to the mean goal (after done()).
  [[nodiscard]] Result result() const;

 private:
  [[nodiscard]] std::size_t steps_per_axis() const;
  [[nodiscard]] std::size_t bins_per_axis() const;
  EptOptions opt_;
  Eigen::Vector3d u_;
  Eigen::Vector3d v_;
  Eigen::Vector3d origin_;
  Eigen::Vector3d goal_sum_ = Eigen::Vector3d::Zero();
  double goals_ = 0.0;
  std::vector<double> sum_;  // per half-step bin of where the probe was (u bins, then v bins)
  std::vector<int> n_;
};

struct BeamOptions {
  double peak = 7.7;        ///< on the axis (Table 2: 7.68 mV)
  double sigma_mm = 3.9;    ///< Gaussian width (Table 2: about 4.5 mV at ±4 mm)
  double rel_noise = 0.03;  ///< relative noise of one reading
};

/// The energy the robot probe at `probe_tip_mm` receives from a freehand probe at T_B_F (its
/// beam along its z axis).
double received_energy(const Eigen::Isometry3d& T_B_F, const Eigen::Vector3d& probe_tip_mm,
                       const BeamOptions& beam, std::mt19937_64& rng);

}  // namespace sonoservo::world
