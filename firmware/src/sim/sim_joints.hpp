// In-process simulated joints: per joint a motor driving a rigid inertia with viscous and
// Coulomb friction (stiction at rest), an end stop, effort saturation and a quantising encoder.
// Torque drives take an effort command; position drives take a setpoint that an internal stiff
// PD loop (emulating the drive's own position loop) follows. Pure logic: the time step is an
// argument, fixed capacity, no allocation.
//
// Integration: semi-implicit Euler with sub-steps of at most `max_substep_ns`; the viscous term
// is integrated implicitly (stable for any damping) and Coulomb friction can stop the joint
// within a step (no chatter through zero velocity).
//
// Units as in board/board.hpp: joint units (ju) rad or mm, effort N·m or N.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "board/board.hpp"
#include "kinematics/kinematics.hpp"

namespace sonoservo::fw {

/// Faults the simulation can be told to inject (safety tests).
enum class SimFault : std::uint8_t {
  kNone,
  kDriveOff,       ///< drive trips: no effort, the joint coasts; reported in status
  kEncoderFrozen,  ///< measured position stops updating; not reported (a silent fault)
  kRunaway,        ///< full positive effort whatever is commanded; not reported
  kNoHeartbeat,    ///< drive stops answering: reading goes stale (alive = false)
};

struct SimJoint {
  JointType type = JointType::kRevolute;
  DriveMode mode = DriveMode::kTorque;
  SimJointParams p;
  double q_min = -1e9;  ///< hard stops [ju]
  double q_max = 1e9;
};

struct SimJointsConfig {
  std::size_t n_joints = 0;
  std::array<SimJoint, kMaxJoints> joint{};
  std::int64_t max_substep_ns = 100'000;  ///< integration sub-step bound
};

/// Builds the simulation of a board (its joints' sim parameters, drive modes, hard stops at the
/// joint range widened by the end-stop margin). Requires board.has_sim.
SimJointsConfig sim_config_from_board(const Board& board);

/// What a drive reports for one joint.
struct SimReading {
  double position = 0.0;  ///< measured (quantised) [ju]
  double velocity = 0.0;  ///< from the measured position over the last step [ju/s]
  double effort = 0.0;    ///< effort applied by the motor in the last sub-step [N·m] or [N]
  bool fault = false;     ///< drive reports a fault (kDriveOff)
  bool alive = true;      ///< drive answered this cycle (false under kNoHeartbeat)
};

class SimJoints {
 public:
  SimJoints() = default;
  explicit SimJoints(const SimJointsConfig& cfg);

  /// Puts every joint at rest at q (clamped to the end stops), commands cleared, faults kept.
  void reset(const JointVector& q);

  /// Torque drives: effort command [N·m] or [N]; false (ignored) for a position drive or a bad
  /// index. Saturated at the joint's effort_max when applied.
  bool command_effort(std::size_t i, double effort);
  /// Position and velocity drives (a velocity drive is emulated as a position loop following
  /// the setpoint its caller integrates): setpoint [ju] and optional velocity feedforward
  /// [ju/s]; false (ignored) for a torque drive or a bad index.
  bool command_position(std::size_t i, double q_ref, double v_ref = 0.0);

  /// Advances the simulation by dt_ns (> 0), in sub-steps of at most max_substep_ns.
  void step(std::int64_t dt_ns);

  [[nodiscard]] SimReading read(std::size_t i) const;
  [[nodiscard]] std::size_t n_joints() const { return cfg_.n_joints; }

  /// Fault injection (and clearing with SimFault::kNone).
  void set_fault(std::size_t i, SimFault f);
  [[nodiscard]] SimFault fault(std::size_t i) const;

  /// Ground truth, for tests: true position [ju] and velocity [ju/s].
  [[nodiscard]] double true_position(std::size_t i) const;
  [[nodiscard]] double true_velocity(std::size_t i) const;
  /// External disturbance effort added to the motor's (e.g. a push) [N·m] or [N].
  void set_disturbance(std::size_t i, double effort);

 private:
  struct State {
    double q = 0.0;
    double v = 0.0;
    double q_meas = 0.0;
    double q_meas_prev = 0.0;
    double v_meas = 0.0;
    double cmd_effort = 0.0;
    double cmd_q = 0.0;
    double cmd_v = 0.0;
    double applied = 0.0;
    double disturbance = 0.0;
    SimFault fault = SimFault::kNone;
  };

  void substep(std::size_t i, double dt_s);
  [[nodiscard]] double quantise(std::size_t i, double q) const;

  SimJointsConfig cfg_;
  std::array<State, kMaxJoints> s_{};
};

}  // namespace sonoservo::fw
