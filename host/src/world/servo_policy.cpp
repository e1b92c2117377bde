#include "world/servo_policy.hpp"

#include <algorithm>
#include <cmath>

namespace sonoservo::world {

InstrumentServo::InstrumentServo(const ServoOptions& opt, const Eigen::Isometry3d& T_r_i)
    : opt_(opt), T_r_i_(T_r_i) {
  opt_.gain = std::clamp(opt_.gain, 1e-3, 1.0);
}

void InstrumentServo::set_target(const Eigen::Vector3d& target_image_mm) {
  target_ = target_image_mm;
  if (have_tip_) {
    segment_start_ = last_tip_;
    have_start_ = true;
    start_pending_ = false;
  } else {
    start_pending_ = true;
  }
}

Eigen::Vector3d InstrumentServo::carrot(const Eigen::Vector3d& tip) const {
  if (!(opt_.waypoint_spacing_mm > 0.0) || !have_start_) return target_;
  const Eigen::Vector3d seg = target_ - segment_start_;
  const double len = seg.norm();
  if (len < 1e-9) return target_;
  const Eigen::Vector3d u = seg / len;
  // Progress of the tip along the segment, then the carrot a spacing ahead of it.
  const double s = std::clamp((tip - segment_start_).dot(u), 0.0, len);
  const double ahead = std::min(len, s + opt_.waypoint_spacing_mm);
  return segment_start_ + ahead * u;
}

ServoOutput InstrumentServo::update(const ServoInput& in) {
  ServoOutput out;
  if (!in.tracked || !in.tip_image_mm.allFinite() || !in.robot_tip_mm.allFinite()) return out;
  last_tip_ = in.tip_image_mm;
  have_tip_ = true;
  if (start_pending_) {
    segment_start_ = in.tip_image_mm;
    have_start_ = true;
    start_pending_ = false;
  }
  out.carrot_image_mm = carrot(in.tip_image_mm);
  out.error_image_mm = (target_ - in.tip_image_mm).norm();
  Eigen::Vector3d goal;
  if (opt_.mapping == Mapping::kAbsolute) {
    goal = T_r_i_ * out.carrot_image_mm;
  } else {
    const Eigen::Vector3d e_i = out.carrot_image_mm - in.tip_image_mm;
    goal = in.robot_tip_mm + opt_.gain * (T_r_i_.linear() * e_i);
  }
  // A goal jump larger than the controller accepts would be refused: approach in steps.
  const Eigen::Vector3d step = goal - in.robot_tip_mm;
  const double n = step.norm();
  if (opt_.max_step_mm > 0.0 && n > opt_.max_step_mm) {
    goal = in.robot_tip_mm + step * (opt_.max_step_mm / n);
  }
  out.goal_robot_mm = goal;
  out.valid = goal.allFinite();
  return out;
}

}  // namespace sonoservo::world
