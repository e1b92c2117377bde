#include "world/ept_follow.hpp"

#include <cmath>

namespace sonoservo::world {

bool EptFollower::still(Eigen::Vector3d& mean) const {
  if (window_.size() < 6) return false;
  const double newest = window_.back().t_s;
  if (newest - window_.front().t_s < 0.9 * opt_.still_window_s) return false;
  const double mid = newest - 0.5 * opt_.still_window_s;
  Eigen::Vector3d old_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d new_sum = Eigen::Vector3d::Zero();
  double n_old = 0.0;
  double n_new = 0.0;
  for (const Stamped& s : window_) {
    if (s.t_s < mid) {
      old_sum += s.p;
      n_old += 1.0;
    } else {
      new_sum += s.p;
      n_new += 1.0;
    }
  }
  if (n_old < 3.0 || n_new < 3.0) return false;
  mean = (old_sum + new_sum) / (n_old + n_new);
  return (old_sum / n_old - new_sum / n_new).norm() < opt_.still_mm;
}

void EptFollower::abandon(const std::string& why) {
  failure_ = why;
  ++abandoned_;
  scan_.reset();
  window_.clear();  // a new still period before the next scan
  phase_ = abandoned_ >= opt_.max_attempts ? Phase::kGaveUp : Phase::kWaiting;
}

Eigen::Vector3d EptFollower::on_goal(double t_s, const Eigen::Isometry3d& T_goal,
                                     const Eigen::Vector3d& filtered_mm) {
  if (!std::isfinite(t_s) || !T_goal.matrix().allFinite() || !filtered_mm.allFinite()) {
    return filtered_mm;
  }
  window_.push_back({t_s, T_goal.translation()});
  while (!window_.empty() && window_.front().t_s < t_s - opt_.still_window_s) window_.pop_front();
  Eigen::Vector3d mean;
  if (phase_ == Phase::kWaiting && t_s - last_energy_t_ <= opt_.energy_max_age_s && still(mean)) {
    R_goal_ = T_goal.linear();
    scan_.emplace(opt_.scan, R_goal_.col(0), R_goal_.col(1), filtered_mm);
    scan_t0_ = t_s;
    scan_mean_ = mean;
    ++started_;
    phase_ = Phase::kScanning;
  }
  if (phase_ == Phase::kScanning) {
    const double ts = t_s - scan_t0_;
    Eigen::Vector3d now_mean = Eigen::Vector3d::Zero();
    for (const Stamped& s : window_) now_mean += s.p;
    now_mean /= static_cast<double>(window_.size());
    if ((now_mean - scan_mean_).norm() > opt_.abort_mm) {
      abandon("the freehand probe moved during the scan");
    } else if (scan_->done(ts)) {
      const EptScan::Result r = scan_->result();
      if (r.ok) {
        result_ = r;
        c_goal_ = R_goal_.transpose() * r.correction_mm;
        scan_.reset();
        phase_ = Phase::kDone;
      } else {
        abandon(r.error);
      }
    } else {
      scan_->add_goal(filtered_mm);
      return filtered_mm + scan_->offset(ts);
    }
  }
  if (phase_ == Phase::kDone) return filtered_mm + T_goal.linear() * c_goal_;
  return filtered_mm;
}

void EptFollower::on_energy(double t_s, double energy, const Eigen::Vector3d& tip_mm) {
  if (!std::isfinite(t_s) || !std::isfinite(energy) || !tip_mm.allFinite()) return;
  last_energy_t_ = t_s;
  if (phase_ != Phase::kScanning) return;
  scan_->add_reading(t_s - scan_t0_, energy, tip_mm);
  ++readings_;
}

void EptFollower::on_lost(double /*t_s*/) {
  window_.clear();
  if (phase_ == Phase::kScanning) abandon("the marker was lost during the scan");
}

}  // namespace sonoservo::world
