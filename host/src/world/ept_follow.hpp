// EPT refinement for a streaming follower (`sonoservo track follow --ept`): the lock-step run
// knows when the technician holds the probe still; a real follower has to see it. EptFollower
// watches the chain's goals, and when the freehand probe has been still for a second it runs an
// EptScan (world/ept_scan.hpp) on the energy readings that arrive meanwhile (OpenIGTLink SENSOR
// from a hydrophone or the receiving probe), then adds the peak's offsets to every later goal.
//
// Still: the mean goal over the newest half of a `still_window_s` window differs from the mean
// over the older half by less than `still_mm` (means, because one goal carries the tracker's
// orientation noise through the ~185 mm lever: about 1 mm). A probe moved during the scan (the
// same test against the scan's first mean, with `abort_mm`) or a marker lost abandons the scan;
// the follower waits for the next still period. One successful scan per run; no scan starts
// without recent energy readings, and after `max_attempts` abandoned scans it stops trying.
//
// Times s (any monotonic origin), positions mm in the robot base frame. Pure logic.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "world/ept_scan.hpp"

namespace sonoservo::world {

struct EptFollowOptions {
  EptOptions scan;
  double still_window_s = 1.0;  ///< the probe must be still this long before a scan
  double still_mm = 1.0;        ///< largest change of the mean goal counted as still
  double abort_mm = 2.0;        ///< the probe moved this far during the scan: abandon it
  /// A scan starts only if an energy reading arrived this recently (no sensor: no scan).
  double energy_max_age_s = 0.5;
  std::size_t max_attempts = 3;  ///< scans abandoned before the follower gives up
};

class EptFollower {
 public:
  /// kDone: a scan succeeded and corrects the goals; kGaveUp: max_attempts scans abandoned.
  enum class Phase : std::uint8_t { kWaiting, kScanning, kDone, kGaveUp };

  explicit EptFollower(const EptFollowOptions& opt) : opt_(opt) {}

  /// One goal of the chain at `t_s`: `T_goal` is the unfiltered T_GOAL (its translation and
  /// its axes: the scan runs along its x and y, the probe's lateral axes), `filtered_mm` the
  /// goal the follower would send. Returns the goal to send: `filtered_mm`, plus the scan's
  /// offset while scanning, plus the correction after a scan succeeded.
  Eigen::Vector3d on_goal(double t_s, const Eigen::Isometry3d& T_goal,
                          const Eigen::Vector3d& filtered_mm);
  /// One energy reading taken at `t_s` with the probe tip where the encoders put it then.
  void on_energy(double t_s, double energy, const Eigen::Vector3d& tip_mm);
  /// The marker was lost: a scan in progress is abandoned.
  void on_lost(double t_s);

  [[nodiscard]] Phase phase() const { return phase_; }
  /// The successful scan's result (phase() == kDone).
  [[nodiscard]] const EptScan::Result& result() const { return result_; }
  /// Scans started, and abandoned (the probe moved, the marker was lost, the fit failed).
  [[nodiscard]] std::size_t scans_started() const { return started_; }
  [[nodiscard]] std::size_t scans_abandoned() const { return abandoned_; }
  /// Why the last scan was abandoned (empty if none was).
  [[nodiscard]] const std::string& last_failure() const { return failure_; }
  /// Energy readings used by scans.
  [[nodiscard]] std::uint64_t readings() const { return readings_; }

 private:
  struct Stamped {
    double t_s;
    Eigen::Vector3d p;
  };
  [[nodiscard]] bool still(Eigen::Vector3d& mean) const;
  void abandon(const std::string& why);

  EptFollowOptions opt_;
  Phase phase_ = Phase::kWaiting;
  std::deque<Stamped> window_;  // raw goals of the last still_window_s
  std::optional<EptScan> scan_;
  double scan_t0_ = 0.0;
  double last_energy_t_ = -1e300;
  Eigen::Vector3d scan_mean_ = Eigen::Vector3d::Zero();  // raw goal mean when the scan started
  Eigen::Matrix3d R_goal_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d c_goal_ = Eigen::Vector3d::Zero();  // the correction in the goal frame
  EptScan::Result result_;
  std::size_t started_ = 0;
  std::size_t abandoned_ = 0;
  std::uint64_t readings_ = 0;
  std::string failure_;
};

}  // namespace sonoservo::world
