// The joint-level controller: mode machine, safety supervisor, port projection, jerk-limited
// Cartesian path, inverse kinematics and joint control, over any JointBus. One step() per
// control cycle. Pure logic: time is an argument; everything is sized at construction and
// step() does not allocate.
//
// Data flow of a cycle while following:
//   GOAL tip target p_R ─ port (fulcrum) projection → tool-point goal ─ supervisor.check_goal
//   (the board's workspace bounds the tool point) ─ goal IK (full budget: can the arm get
//   there?) ─ CartesianPath.retarget … step(dt) (the board's law: jerk-limited, or the paper's
//   eq. 9) → tool setpoint ─ in-loop IK (Kinematics::track: small budget, seeded with the last
//   joint setpoint) → q_ref ─ joint PD + feedforward (torque drives) or q_ref (position drives)
//   ─ bus
// Point-to-point moves in joint space (home, workspace view, move-joint) use one jerk-limited
// generator per joint instead.
//
// The in-loop solve never reports a false success: when it does not converge within its
// budget (kNotConverged), the unconverged iterate is dropped and the joints dead-reckon for that
// cycle at their last good velocity (the tool setpoint is then FK of those joints, checked by
// the supervisor as always); the next cycle solves for the path's next setpoint from there. The
// kMaxIkMisses-th miss in a row, or any other IK failure, raises the joint-limit fault (hold at
// the last setpoint).
//
// The motion is position-only: a GOAL or MOVE_CARTESIAN carrying an orientation is refused with
// ORIENTATION_NOT_CONTROLLABLE (docs/controller.md).
#pragma once

#include <array>
#include <cstdint>

#include "app/mode_machine.hpp"
#include "board/board.hpp"
#include "bus/joint_bus.hpp"
#include "kinematics/kinematics.hpp"
#include "motion/cartesian_path.hpp"
#include "motion/jerk_limited.hpp"
#include "safety/supervisor.hpp"
#include "sonoservo/protocol/messages.hpp"

namespace sonoservo::fw {

/// Answer to a command: ACK (reason kNone) or NACK with the reason; nothing moved on a NACK.
struct Outcome {
  protocol::Reason reason = protocol::Reason::kNone;
  [[nodiscard]] bool ok() const { return reason == protocol::Reason::kNone; }
};

/// External inputs sampled each cycle (force sensor, e-stop line).
struct ExternalInputs {
  double force_n = 0.0;     ///< force magnitude [N]
  bool force_valid = true;  ///< false: a force source is configured but has no valid reading
  bool estop = false;       ///< asserted (also when an e-stop source is lost or unknown)
};

/// Supervisor limits from a board.
SafetyConfig safety_config_from_board(const Board& b);

/// Fulcrum projection: the instrument passes through the port, so the wrist lies on the line
/// from the tip through the port, δ from the tip: p_W = p_R + δ·(b_R − p_R)/‖b_R − p_R‖.
/// This is eq. 3 of the servoing paper with the direction of the unit vector reversed (as
/// printed, eq. 3 puts the wrist beyond the tip, on the side away from the port). False when
/// the tip is at the port.
bool fulcrum_wrist_from_tip(const PortConfig& port, const Eigen::Vector3d& tip_mm,
                            Eigen::Vector3d& wrist_mm);
/// Inverse: the tip δ from the wrist along the line through the port.
bool fulcrum_tip_from_wrist(const PortConfig& port, const Eigen::Vector3d& wrist_mm,
                            Eigen::Vector3d& tip_mm);

class JointController {
 public:
  /// In-loop IK misses (kNotConverged) in a row that raise the joint-limit fault: at most
  /// kMaxIkMisses − 1 cycles in a row are dead-reckoned.
  static constexpr int kMaxIkMisses = 3;
  /// A cycle later than this many periods after the previous one (the loop stalled) advances
  /// the motion by only this many periods when the drives held their last setpoint meanwhile
  /// (every drive of the board a position drive): the motion resumes where the drives stopped
  /// instead of jumping its setpoint ahead by the whole gap. Velocity and torque drives kept
  /// moving on the last command: there the motion takes the whole gap. Watchdogs still run on
  /// real time.
  static constexpr std::int64_t kMaxStepPeriods = 2;

  /// The step of a cycle dt_ns long on a board of period period_ns: dt_ns, at most
  /// kMaxStepPeriods · period_ns [ns]. The simulated plant is advanced by the same bound, so a
  /// stall of the host computer is not simulated as motion of the robot.
  [[nodiscard]] static std::int64_t bounded_step_ns(std::int64_t dt_ns, std::int64_t period_ns) {
    const std::int64_t cap = kMaxStepPeriods * period_ns;
    return period_ns > 0 && dt_ns > cap ? cap : dt_ns;
  }

  /// `kin` and `bus` must outlive the controller. The robot starts off, at the bus's current
  /// position.
  JointController(const Board& board, const Kinematics& kin, JointBus& bus);

  Outcome on_command(const protocol::Command& c, std::int64_t now_ns);
  Outcome on_goal(const protocol::Goal& g, std::int64_t now_ns);
  /// A new host session replaced the old one: following and moves commanded by the old host
  /// stop here (hold).
  void on_session_opened(std::int64_t now_ns);
  /// The plant is simulated in this process and advanced by bounded_step_ns(): every step is
  /// bounded, torque drives included, so the controller stays in step with the plant.
  void bound_every_step() { hold_on_stall_ = true; }
  /// One control cycle of length dt_s ending at now_ns. `last_host_rx_ns`: last authentic frame.
  void step(std::int64_t now_ns, double dt_s, std::int64_t last_host_rx_ns, bool overrun,
            const ExternalInputs& ext = {});

  [[nodiscard]] protocol::State state(std::int64_t now_ns) const;
  [[nodiscard]] protocol::Mode mode() const { return mode_; }
  [[nodiscard]] std::uint32_t faults() const { return supervisor_.active(); }
  /// Faults raised in the last step (for FAULT events) and the detail of the first.
  [[nodiscard]] const Verdict& last_verdict() const { return verdict_; }
  /// Instrument tip (port robots) or tool point, from the measured joints [mm].
  [[nodiscard]] Eigen::Vector3d tip_mm() const;
  [[nodiscard]] const JointVector& q_measured() const { return q_meas_; }
  /// Id of the last GOAL applied (0 before the first).
  [[nodiscard]] std::uint32_t last_goal_id() const { return last_goal_id_; }
  [[nodiscard]] const JointVector& q_reference() const { return q_ref_; }
  [[nodiscard]] const Board& board() const { return board_; }
  /// Tool-point setpoint of the last cycle (base frame) [mm].
  [[nodiscard]] const Eigen::Vector3d& tool_reference_mm() const { return tool_ref_mm_; }
  /// In-loop IK cycles in a row that did not converge (0 after a converged one).
  [[nodiscard]] int ik_misses() const { return ik_misses_; }
  /// Cycles whose motion step was bounded (kMaxStepPeriods), and the motion time they lost [ns].
  [[nodiscard]] std::uint64_t late_steps() const { return late_steps_; }
  [[nodiscard]] std::int64_t late_time_ns() const { return late_time_ns_; }

 private:
  enum class Space : std::uint8_t { kNone, kCartesian, kJoint };
  enum class AfterStop : std::uint8_t { kHold, kOff, kFault };

  bool apply(Event e);
  Outcome refuse_if_latched() const;
  void start_joint_move(const JointVector& target);
  bool start_cartesian_move(const Eigen::Vector3d& tool_target_mm, double speed_mm_s);
  void brake();
  void sync_to_measured();
  void react(const Verdict& v);
  void run_motion(double dt_s);
  /// Homing through the drives (JointBus::start_homing): watches it, then moves home.
  void step_bus_homing();
  void track_path(double dt_s);
  void command_joints(double dt_s);
  [[nodiscard]] bool motion_settled() const;
  [[nodiscard]] bool tool_goal_from_tip(const Eigen::Vector3d& tip_mm,
                                        Eigen::Vector3d& tool_mm) const;

  const Board& board_;
  const Kinematics& kin_;
  JointBus& bus_;
  Supervisor supervisor_;
  CartesianPath path_;
  std::array<JerkLimitedPath, kMaxJoints> joint_path_;
  std::size_t n_;

  protocol::Mode mode_ = protocol::Mode::kOff;
  Space space_ = Space::kNone;
  AfterStop after_stop_ = AfterStop::kHold;
  bool resume_on_valid_ = false;
  bool view_after_hold_ = false;
  PortConfig port_;

  JointVector q_meas_ = JointVector::Zero();
  JointVector qd_meas_ = JointVector::Zero();
  JointVector q_ref_ = JointVector::Zero();
  JointVector qd_ref_ = JointVector::Zero();
  JointVector qdd_ref_ = JointVector::Zero();
  JointVector effort_ = JointVector::Zero();
  Eigen::Vector3d tool_ref_mm_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d tool_vel_ref_mm_s_ = Eigen::Vector3d::Zero();

  std::array<JointFeedback, kMaxJoints> feedback_{};
  std::array<JointCommand, kMaxJoints> command_{};
  Verdict verdict_;
  std::uint32_t last_goal_id_ = 0;
  bool have_goal_ = false;
  bool target_valid_ = true;
  std::int64_t last_goal_ns_ = 0;
  std::int64_t last_host_rx_ns_ = 0;
  std::int64_t now_ns_ = 0;
  double dt_prev_s_ = 0.0;  ///< length of the previous cycle [s], 0 after a re-sync
  bool homed_ = false;
  bool bus_homing_ = false;     ///< the drives are homing themselves (CiA 402 homing mode)
  int ik_misses_ = 0;           ///< in-loop IK cycles in a row without convergence
  bool hold_on_stall_ = false;  ///< every drive holds its setpoint when the loop stalls
  std::uint64_t late_steps_ = 0;
  std::int64_t late_time_ns_ = 0;
};

}  // namespace sonoservo::fw
