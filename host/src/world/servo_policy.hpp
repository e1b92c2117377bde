// The goal policy of instrument servoing (servoing paper §II, eqs. 1–2), written as a closed
// loop on the error measured in the image rather than as the paper's one-shot mapping.
//
// The paper maps the target through the registration: p_R = T_R^I p_I (eq. 2), T_R^I = T_R^W
// T_W^M T_M^I (eq. 1). Every error in that chain (the wrist-to-marker calibration, the port
// model that puts the tip δ from the wrist) then becomes a steady tip error; the paper reports
// up to 5 mm. Here each tracked volume gives the tip error in the image, e_I = p*_I − p_I, and
// the goal is the robot's own tip estimate at the volume's time plus that error rotated into
// the robot frame:
//   goal_R = tip_R(t_volume) + k · R_R^I · e_I                                   (closed loop)
// which is an integrator on the image error: a translation error of the registration, a wrong
// instrument length or a wrong port cannot leave a steady error; a rotation error of R_R^I only
// slows convergence (it stays stable below 90°, and for k ≤ 1 below about 60°). The paper's
// absolute form is kept (`Mapping::kAbsolute`) for the experiments that show the difference.
//
// Waypoints (the paper's §V remedy for x/y drift at low speed, where the error "was calculated
// relative to the target point as opposed to the instrument path"): the image target is a
// carrot on the straight image segment from where the motion started to the target, at most
// `waypoint_spacing_mm` ahead of the tip's projection on it, so errors across the path are
// corrected all along it instead of only at the end.
//
// Pure logic: no allocation, no clock.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>

namespace sonoservo::world {

enum class Mapping : std::uint8_t {
  kClosedLoop,  ///< goal = robot tip + k · R e_I (default)
  kAbsolute,    ///< goal = T_R^I p*_I (the paper's eq. 2)
};

struct ServoOptions {
  Mapping mapping = Mapping::kClosedLoop;
  double gain = 0.8;                 ///< k, in (0, 1]
  double waypoint_spacing_mm = 0.0;  ///< 0: no waypoints, the goal is the target itself
  /// A goal further than this from the tip is clamped (the controller refuses goal jumps over
  /// `safety.goal_step_max_mm` of the tool point, which moves up to ~1.3× the tip via the port).
  double max_step_mm = 10.0;
  double speed_mm_s = 0.0;  ///< GOAL speed limit (0: the board's default)
};

/// What one tracked volume tells the policy.
struct ServoInput {
  bool tracked = false;                                    ///< a trusted pose (filter valid)
  Eigen::Vector3d tip_image_mm = Eigen::Vector3d::Zero();  ///< tracked tip p_I
  Eigen::Vector3d robot_tip_mm =
      Eigen::Vector3d::Zero();  ///< controller's tip at the volume's time
};

struct ServoOutput {
  bool valid = false;  ///< false: target lost (GOAL target_valid = 0, the robot holds)
  Eigen::Vector3d goal_robot_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d carrot_image_mm = Eigen::Vector3d::Zero();  ///< the image point aimed at
  double error_image_mm = 0.0;  ///< ‖p*_I − p_I‖ to the final target
};

class InstrumentServo {
 public:
  /// `T_r_i`: the registration (image frame in the robot frame) as calibrated.
  InstrumentServo(const ServoOptions& opt, const Eigen::Isometry3d& T_r_i);

  /// New image target p*_I [mm]; the waypoint segment starts at the last tracked tip.
  void set_target(const Eigen::Vector3d& target_image_mm);
  /// One tracked volume → one goal.
  ServoOutput update(const ServoInput& in);

  [[nodiscard]] const Eigen::Vector3d& target() const { return target_; }
  [[nodiscard]] const ServoOptions& options() const { return opt_; }
  void set_registration(const Eigen::Isometry3d& T_r_i) { T_r_i_ = T_r_i; }
  /// GOAL speed limit [mm/s] from now on (0: the board's).
  void set_speed(double speed_mm_s) { opt_.speed_mm_s = speed_mm_s; }

 private:
  [[nodiscard]] Eigen::Vector3d carrot(const Eigen::Vector3d& tip_image_mm) const;

  ServoOptions opt_;
  Eigen::Isometry3d T_r_i_;
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d segment_start_ = Eigen::Vector3d::Zero();
  bool have_start_ = false;
  bool start_pending_ = true;
  Eigen::Vector3d last_tip_ = Eigen::Vector3d::Zero();
  bool have_tip_ = false;
};

}  // namespace sonoservo::world
