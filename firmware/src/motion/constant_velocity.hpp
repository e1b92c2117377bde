// Constant-velocity waypoint stepper of the servoing paper, eq. 9 (pure logic, no allocation).
//
//   p_s(i+1) = p_s(i) + v·T · (p_w − p_s(i)) / ‖p_w − p_s(i)‖                        (eq. 9)
//
// p_s is the intermediate waypoint for the wrist, p_w the wrist goal, v the speed [mm/s] and T
// the sampling interval [s]. As published the step overshoots and then chatters around p_w
// once ‖p_w − p_s‖ < v·T; here the step snaps to p_w instead (‖p_w − p_s‖ ≤ v·T → p_s = p_w),
// so the waypoint never passes the goal.
//
// This is the paper's generator, kept for comparison and for tests: it has a velocity step at
// every retarget and an unbounded acceleration. The controller's default is JerkLimitedPath.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace sonoservo::fw {

enum class StepStatus : std::uint8_t {
  kMoving,        ///< moved v·T toward the goal
  kArrived,       ///< snapped to the goal (or was already there)
  kInvalidInput,  ///< non-finite goal, v < 0 or T < 0: the waypoint did not move
};

class ConstantVelocityPath {
 public:
  explicit ConstantVelocityPath(const Eigen::Vector3d& start_mm = Eigen::Vector3d::Zero())
      : waypoint_mm_(start_mm) {}

  void reset(const Eigen::Vector3d& position_mm) { waypoint_mm_ = position_mm; }

  /// One update of eq. 9 toward `goal_mm` at `speed_mm_s` over `period_s`; returns the new
  /// waypoint. `last_status()` says what happened.
  const Eigen::Vector3d& step(const Eigen::Vector3d& goal_mm, double speed_mm_s, double period_s);

  [[nodiscard]] const Eigen::Vector3d& waypoint() const { return waypoint_mm_; }
  [[nodiscard]] StepStatus last_status() const { return status_; }

 private:
  Eigen::Vector3d waypoint_mm_;
  StepStatus status_ = StepStatus::kArrived;
};

}  // namespace sonoservo::fw
