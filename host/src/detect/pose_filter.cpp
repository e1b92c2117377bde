// The α-β filter with gating on θ and t (pose_filter.hpp).
#include "detect/pose_filter.hpp"

#include <algorithm>
#include <cmath>

#include "tracking/marker_pose.hpp"

namespace sonoservo::detect {

PoseFilter::PoseFilter(PoseFilterOptions opt, tracking::InstrumentGeometry geometry)
    : opt_(opt), geometry_(geometry) {}

void PoseFilter::reset() {
  const PoseFilterCounters keep = counters_;
  *this = PoseFilter(opt_, geometry_);
  counters_ = keep;
}

bool PoseFilter::frames_agree(const tracking::InstrumentFrame& a,
                              const tracking::InstrumentFrame& b) const {
  if (!a.ok() || !b.ok()) return false;
  const double c = std::clamp(a.z_axis().dot(b.z_axis()), -1.0, 1.0);
  if (std::acos(c) > opt_.gate_axis_rad) return false;
  const Eigen::Vector3d d = a.origin_mm() - b.origin_mm();
  const Eigen::Vector3d z = b.z_axis();
  return (d - d.dot(z) * z).norm() <= opt_.gate_axis_mm;
}

FilteredPose PoseFilter::update(const Detection& d, double time_s) {
  FilteredPose out;
  const bool usable = d.ok() && d.frame.ok();
  double dt = initialised_ ? time_s - last_time_s_ : 0.0;
  if (!(dt >= 0.0) || !std::isfinite(dt)) dt = 0.0;  // time went backwards: no prediction
  last_time_s_ = time_s;

  auto initialise = [&](double theta, double t) {
    initialised_ = true;
    theta_ = theta;
    t_ = t;
    theta_rate_ = 0.0;
    t_rate_ = 0.0;
    consistent_ = 1;
    coasting_ = 0;
    refused_in_row_ = 0;
    last_frame_ = d.frame;
    ++counters_.initialised;
    out.event = FilterEvent::kInitialised;
  };

  if (!initialised_) {
    if (usable) {
      initialise(d.marker.theta_rad, d.marker.t_mm);
    } else {
      ++counters_.lost;
      out.event = FilterEvent::kLost;
    }
  } else {
    // Predict.
    const double p_theta = tracking::wrap_two_pi(theta_ + theta_rate_ * dt);
    const double p_t = t_ + t_rate_ * dt;
    if (usable) {
      const double r_theta = tracking::angle_difference_rad(d.marker.theta_rad, p_theta);
      const double r_t = d.marker.t_mm - p_t;
      if (std::abs(r_theta) <= opt_.gate_theta_rad && std::abs(r_t) <= opt_.gate_t_mm &&
          frames_agree(d.frame, last_frame_)) {
        last_frame_ = d.frame;
        theta_ = tracking::wrap_two_pi(p_theta + opt_.alpha * r_theta);
        t_ = p_t + opt_.alpha * r_t;
        if (dt > 0.0) {
          theta_rate_ = std::clamp(theta_rate_ + opt_.beta * r_theta / dt,
                                   -opt_.max_rate_theta_rad_s, opt_.max_rate_theta_rad_s);
          t_rate_ = std::clamp(t_rate_ + opt_.beta * r_t / dt, -opt_.max_rate_t_mm_s,
                               opt_.max_rate_t_mm_s);
        }
        ++consistent_;
        coasting_ = 0;
        refused_in_row_ = 0;
        ++counters_.accepted;
        out.event = FilterEvent::kAccepted;
      } else {
        // Outside the gate: refused. Agreeing refusals in a row mean a real jump.
        const bool agrees = refused_in_row_ > 0 &&
                            std::abs(tracking::angle_difference_rad(
                                d.marker.theta_rad, refused_theta_)) <= opt_.gate_theta_rad &&
                            std::abs(d.marker.t_mm - refused_t_) <= opt_.gate_t_mm &&
                            frames_agree(d.frame, refused_frame_);
        refused_in_row_ = agrees ? refused_in_row_ + 1 : 1;
        refused_theta_ = d.marker.theta_rad;
        refused_t_ = d.marker.t_mm;
        refused_frame_ = d.frame;
        theta_ = p_theta;
        t_ = p_t;
        ++coasting_;
        ++counters_.gated;
        out.event = FilterEvent::kGated;
        if (refused_in_row_ >= opt_.reacquire_after) initialise(d.marker.theta_rad, d.marker.t_mm);
      }
    } else {
      theta_ = p_theta;
      t_ = p_t;
      ++coasting_;
      ++counters_.coasted;
      out.event = FilterEvent::kCoasted;
    }
    if (coasting_ > opt_.max_coast) {
      initialised_ = false;
      consistent_ = 0;
      ++counters_.lost;
      out.event = FilterEvent::kLost;
    }
  }

  out.theta_rad = theta_;
  out.t_mm = t_;
  out.theta_rate_rad_s = theta_rate_;
  out.t_rate_mm_s = t_rate_;
  out.coasting = coasting_;
  out.valid = initialised_ && consistent_ >= opt_.lock_after && coasting_ <= opt_.max_coast;
  if (out.valid) {
    // This volume's shaft when it agrees with the last accepted one, else that one.
    const tracking::InstrumentFrame& frame =
        frames_agree(d.frame, last_frame_) ? d.frame : last_frame_;
    tracking::MarkerPose m;
    m.status = tracking::MarkerPoseStatus::kOk;
    m.theta_rad = theta_;
    m.t_mm = t_;
    m.confidence = d.ok() ? d.pose.confidence : 0.0;
    out.pose = tracking::compose_instrument_pose(frame, m, geometry_);
    out.pose.confidence = m.confidence;
  }
  return out;
}

}  // namespace sonoservo::detect
