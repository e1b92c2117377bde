#include "motion/constant_velocity.hpp"

#include <cmath>

namespace sonoservo::fw {

const Eigen::Vector3d& ConstantVelocityPath::step(const Eigen::Vector3d& goal_mm, double speed_mm_s,
                                                  double period_s) {
  if (!goal_mm.allFinite() || !std::isfinite(speed_mm_s) || !std::isfinite(period_s) ||
      speed_mm_s < 0.0 || period_s < 0.0 || !waypoint_mm_.allFinite()) {
    status_ = StepStatus::kInvalidInput;
    return waypoint_mm_;
  }
  const Eigen::Vector3d to_goal = goal_mm - waypoint_mm_;
  const double distance = to_goal.norm();
  const double step_length = speed_mm_s * period_s;  // v·T
  if (distance <= step_length) {
    waypoint_mm_ = goal_mm;  // would reach or pass the goal: snap, never overshoot
    status_ = StepStatus::kArrived;
    return waypoint_mm_;
  }
  waypoint_mm_ += (step_length / distance) * to_goal;
  status_ = StepStatus::kMoving;
  return waypoint_mm_;
}

}  // namespace sonoservo::fw
