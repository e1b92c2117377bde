// Stand-in controller for the protocol milestone: a simulated Cartesian point robot (three
// prismatic axes x, y, z [mm]) behind the operator commands, the GOAL stream and the link
// watchdogs. It exists so the whole chain host → protocol → loop → STATE runs end to end; the
// joint-level controller with kinematics, port projection, jerk-limited paths and the full
// safety supervisor replaces it (issue 3). Pure logic: time is an argument.
#pragma once

#include <array>
#include <cstdint>

#include "sonoservo/protocol/messages.hpp"

namespace sonoservo::fw {

struct PointControllerConfig {
  double max_speed_mm_s = 80.0;     ///< speed limit when the GOAL gives none
  double gain_per_s = 8.0;          ///< approach gain: v = min(vmax, gain · distance)
  double max_accel_mm_s2 = 1000.0;  ///< acceleration limit
  std::array<double, 3> home_mm{0.0, 0.0, 100.0};
  std::array<double, 3> view_mm{0.0, -50.0, 150.0};
  std::array<double, 3> box_min_mm{-150.0, -150.0, 20.0};  ///< workspace box
  std::array<double, 3> box_max_mm{150.0, 150.0, 250.0};
  std::int64_t hold_timeout_ns = 100'000'000;  ///< host silent → hold
  std::int64_t stop_timeout_ns = 500'000'000;  ///< host silent → stop and disable
  std::int64_t goal_stale_ns = 500'000'000;    ///< following without fresh GOAL → hold
};

/// Answer to a command: ACK (reason kNone) or NACK with the reason.
struct CommandOutcome {
  protocol::Reason reason = protocol::Reason::kNone;
  [[nodiscard]] bool ok() const { return reason == protocol::Reason::kNone; }
};

class PointController {
 public:
  explicit PointController(const PointControllerConfig& cfg = {});

  CommandOutcome on_command(const protocol::Command& c, std::int64_t now_ns);
  /// A GOAL from the host. Refused (robot holds) when stale, outside the box or not following.
  protocol::Reason on_goal(const protocol::Goal& g, std::int64_t now_ns);
  /// A new session replaced the old one: whatever the old host was doing stops here.
  void on_session_opened();
  /// One control cycle. `last_rx_ns`: time of the last authentic frame from the host.
  void step(std::int64_t now_ns, double dt_s, std::int64_t last_rx_ns);

  [[nodiscard]] protocol::State state(std::int64_t now_ns) const;
  [[nodiscard]] protocol::Mode mode() const { return mode_; }
  [[nodiscard]] std::uint32_t faults() const { return faults_; }
  [[nodiscard]] const std::array<double, 3>& tip_mm() const { return pos_; }

 private:
  bool inside(const std::array<double, 3>& p) const;
  void move_to(const std::array<double, 3>& p);
  void raise(protocol::FaultCode f) { faults_ |= 1U << static_cast<unsigned>(f); }
  void clear(protocol::FaultCode f) { faults_ &= ~(1U << static_cast<unsigned>(f)); }

  PointControllerConfig cfg_;
  protocol::Mode mode_ = protocol::Mode::kOff;
  std::array<double, 3> pos_;
  std::array<double, 3> vel_{};
  std::array<double, 3> target_;
  double speed_limit_ = 0.0;
  std::uint32_t faults_ = 0;
  std::uint32_t last_goal_id_ = 0;
  bool have_goal_ = false;
  bool target_valid_ = true;
  std::int64_t last_goal_ns_ = 0;
  bool homed_ = false;
};

}  // namespace sonoservo::fw
