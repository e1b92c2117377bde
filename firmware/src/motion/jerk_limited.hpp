// Online jerk-limited Cartesian path generator: the controller's default (pure logic, fixed-size
// Eigen types, no allocation, no exceptions; time is the `dt_s` argument of step()).
//
// What it guarantees, at every step (up to rounding):
//   ‖v‖ ≤ v_max, ‖a‖ ≤ a_max, ‖a(t+dt) − a(t)‖/dt ≤ j_max — also between samples, so the
//   finite differences of the setpoints obey the same bounds — including right after a
//   retarget while moving in another direction; p, v and a are continuous across retargets.
//
// Method. The state is (p, v, a) in the base frame [mm, mm/s, mm/s²]. A retarget to goal g
// splits the motion into two orthogonal parts that are planned separately and added:
//
//  1. A *lateral* part that bleeds off whatever the old motion does sideways. Take the stop
//     trajectory X(t) of the current state — phase A: ramp the acceleration to zero at full jerk
//     (−j_max·â); phase B: brake the remaining velocity v_f = v + a‖a‖/(2 j_max) along a straight
//     line with a 1-D jerk-limited profile (κ·a_max, κ·j_max; κ = 1/√2 so the other part keeps
//     a share of the limits and corners are rounded rather than stop-and-go). Let P_s = p + X(∞)
//     be where that stop ends and choose the line direction u = (g − P_s)/‖g − P_s‖. The
//     lateral part is X(t) projected onto the plane ⊥ u. It starts with exactly the lateral
//     velocity and acceleration of the current state and, because g − P_s ∥ u, it ends exactly
//     at the lateral offset of g: P⊥(g − p) = P⊥ X(∞). No correction toward the goal, no
//     drift.
//  2. An *along* part: a 1-D time-optimal jerk-limited profile along u from the current
//     along-line state (u·v, u·a) to the along-line distance u·(g − p), at rest; replanned every
//     cycle from its own state (Bellman-consistent), evaluated exactly inside the cycle
//     (piecewise-constant jerk), so it never overshoots a goal it can stop for, and when it
//     cannot (goal closer than the braking distance) it stops at the least overshoot and comes
//     back without oscillating.
//
//  Limits are shared by Pythagoras: while the lateral part runs, the along part gets
//  √(lim² − L(t)²) of each limit, where L(t) is the largest lateral speed / acceleration /
//  jerk over the *rest* of the lateral plan (closed form). L(t) never increases, so the along
//  budget never shrinks, a 1-D plan made with it stays feasible, and |along|² + |lateral|² ≤ lim²
//  holds at all times. When the lateral part ends, the along part gets the full limits.
//
//  From rest the lateral part is empty: motion runs along the straight line to the goal with
//  the 1-D time-optimal profile (and stays on it to rounding). Retargeting in the direction of
//  travel also gives an empty lateral part: no speed dip.
//
//  Feasibility: a retarget from a state whose v and a are collinear (every state reached from
//  rest, or once a lateral part has ended) always splits within the limits: the along part is
//  the cos θ-scaled copy of a viable 1-D state and gets at least cos θ of each limit. A
//  retarget arriving while a lateral part is still running is installed when its split is
//  within the limits (checked: |u·a| within its budget, and neither u·v nor u·v + the speed
//  gained while its acceleration ramps to zero beyond its speed budget); otherwise it is kept
//  pending, the current plan continues, and it is installed as soon as it fits — at the latest
//  when the running lateral part ends, which takes at most a/j + (v + a²/2j)/(κa) + a/j
//  (≈ 0.41 s at the default limits). With random goals about 6 % of retargets wait, ~60 ms on
//  average; streams of nearby goals (tracking) practically never do.
//
// hold(): the along part switches to a time-optimal 1-D stop within its budget and the lateral
// part (itself a stop) runs out: a controlled stop, no goal to overshoot. With collinear v and a
// (no lateral part running: the usual case) it is exactly the time-optimal jerk-limited stop;
// during a lateral part it is a valid but slower stop. It reverses only where the jerk limit
// leaves no choice (deceleration already larger than the remaining speed can absorb).
// reset(p): at rest at p.
//
// Numerics: limits hold to rounding (the split check accepts 1e-9 relative slack; observed
// excess ~1e-13). Cost per step: one closed-form stop evaluation plus a 1-D plan with ≤ 64
// bisection steps on the peak velocity (≈ 1–2 µs per step measured on the development host).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>

#include "motion/limits.hpp"

namespace sonoservo::fw {

/// Building blocks of JerkLimitedPath, exposed for tests.
namespace jl {

/// One axis: position [mm], velocity [mm/s], acceleration [mm/s²].
struct AxisState {
  double x = 0.0;
  double v = 0.0;
  double a = 0.0;
};

/// State after `t_s` of constant jerk [mm/s³] (exact).
AxisState advance(const AxisState& s, double jerk, double t_s);

/// A 1-D profile: up to 7 constant-jerk segments; after the last one, jerk is zero.
struct Segment {
  double duration_s = 0.0;
  double jerk = 0.0;
};

struct Profile {
  static constexpr std::size_t kMaxSegments = 7;
  std::array<Segment, kMaxSegments> seg{};
  std::size_t n = 0;

  /// Appends a segment (ignored when duration ≤ 0); false when full.
  bool push(double duration_s, double jerk);
  [[nodiscard]] double duration_s() const;
  /// State `t_s` after `start` along the profile (zero jerk past the end).
  [[nodiscard]] AxisState at(const AxisState& start, double t_s) const;
};

/// Appends the time-optimal change from velocity `v0`, acceleration `a0` to velocity `v_to` with
/// zero acceleration, under |a| ≤ a_max, |j| ≤ j_max (up to 3 segments).
void append_velocity_change(double v0, double a0, double v_to, double a_max, double j_max,
                            Profile& out);

/// A plan for one axis.
struct AxisPlan {
  Profile profile;
  bool reaches_target = false;  ///< true: the profile ends at rest at the target (or stopped)
};

/// Time-optimal profile (to the bisection tolerance) that brings `s` to rest at `target`, with
/// |v| ≤ cruise, |a| ≤ a_max, |j| ≤ j_max (given that `s` itself is viable for these limits).
/// With cruise ≈ 0 it only stops and reaches_target is false.
AxisPlan plan_to_position(const AxisState& s, double target, double cruise, double a_max,
                          double j_max);

/// Time-optimal stop (velocity and acceleration to zero).
AxisPlan plan_stop(const AxisState& s, double a_max, double j_max);

/// The 3-D stop trajectory X(t) used for the lateral part (see the file comment).
struct StopPlan {
  double t_a_s = 0.0;                             ///< phase A duration ‖a0‖/j
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero();   ///< start velocity
  Eigen::Vector3d a0 = Eigen::Vector3d::Zero();   ///< start acceleration
  Eigen::Vector3d j_a = Eigen::Vector3d::Zero();  ///< phase A jerk −j·â0
  Eigen::Vector3d x_a = Eigen::Vector3d::Zero();  ///< displacement at the end of phase A
  Eigen::Vector3d v_f = Eigen::Vector3d::Zero();  ///< velocity at the end of phase A
  Eigen::Vector3d e = Eigen::Vector3d::Zero();    ///< braking direction v_f/‖v_f‖ (or 0)
  double speed_f = 0.0;                           ///< ‖v_f‖
  Profile brake;                                  ///< phase B along e, from (0, ‖v_f‖, 0)
  double brake_peak = 0.0;                        ///< largest deceleration of phase B
  double brake_jerk = 0.0;                        ///< jerk of phase B
  double t_rampdown_s = 0.0;                      ///< phase B time its last ramp starts

  [[nodiscard]] double duration_s() const;
  [[nodiscard]] Eigen::Vector3d displacement() const;  ///< X(∞)
  void evaluate(double t_s, Eigen::Vector3d& x, Eigen::Vector3d& v, Eigen::Vector3d& a) const;
  /// Largest ‖P⊥ v‖, ‖P⊥ a‖, ‖P⊥ j‖ over [t_s, ∞), P⊥ the projection onto the plane ⊥ u.
  void lateral_maxima(double t_s, const Eigen::Vector3d& u, double& v, double& a, double& j) const;
};

StopPlan make_stop_plan(const Eigen::Vector3d& v0, const Eigen::Vector3d& a0, double j_a,
                        double brake_a, double brake_j);

}  // namespace jl

enum class PathStatus : std::uint8_t {
  kOk,
  kInvalidTarget,  ///< non-finite position; ignored
  kInvalidSpeed,   ///< speed limit not > 0 (or NaN); ignored
  kInvalidLimits,  ///< the generator was built with limits that are not finite and > 0
};

struct PathSetpoint {
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mm_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_mm_s2 = Eigen::Vector3d::Zero();
};

class JerkLimitedPath {
 public:
  /// Share of a_max and j_max that the lateral braking (phase B) uses.
  static constexpr double kLateralBrakeShare = 0.70710678118654752;

  explicit JerkLimitedPath(const PathLimits& limits = {},
                           const Eigen::Vector3d& start_mm = Eigen::Vector3d::Zero());

  /// True when every limit is finite and > 0.
  static bool limits_valid(const PathLimits& limits);

  /// At rest at `position_mm`; drops any goal. kInvalidTarget (unchanged) if not finite.
  PathStatus reset(const Eigen::Vector3d& position_mm);

  /// New goal, any time, also while moving. `speed_limit_mm_s` caps the cruise speed for this
  /// goal (values above v_max mean v_max). The same goal and speed again is a no-op. While the
  /// new goal is pending (retarget_pending()), target() still names the previous one.
  PathStatus retarget(const Eigen::Vector3d& target_mm, double speed_limit_mm_s);
  PathStatus retarget(const Eigen::Vector3d& target_mm) {
    return retarget(target_mm, limits_.v_max_mm_s);
  }

  /// Controlled stop: time-optimal when no lateral part is running, otherwise the along part
  /// stops within its budget while the lateral part runs out. Drops the goal (and any pending
  /// one); the next retarget resumes.
  void hold();

  /// Advances by `dt_s` (> 0, finite; otherwise nothing happens) and returns the new setpoint.
  const PathSetpoint& step(double dt_s);

  [[nodiscard]] const PathSetpoint& setpoint() const { return sp_; }
  [[nodiscard]] const PathLimits& limits() const { return limits_; }
  /// Goal being driven to (after hold(): where the stop ends, once stopped).
  [[nodiscard]] const Eigen::Vector3d& target() const { return target_; }
  /// At rest at the goal (or stopped after hold()) with nothing pending.
  [[nodiscard]] bool settled() const { return settled_; }
  [[nodiscard]] bool holding() const { return holding_; }
  /// A retarget waits for the running lateral part (see the file comment).
  [[nodiscard]] bool retarget_pending() const { return pending_; }
  /// A lateral part is running.
  [[nodiscard]] bool blending() const { return lateral_; }

 private:
  struct Budget {
    double v = 0.0;
    double a = 0.0;
    double j = 0.0;
  };
  bool install(const Eigen::Vector3d& target_mm, double speed_mm_s);
  [[nodiscard]] Budget budget_at(const jl::StopPlan& stop, double t_s,
                                 const Eigen::Vector3d& u) const;
  void advance_along(double dt_s, const Budget& b);

  PathLimits limits_;
  bool limits_ok_ = false;
  PathSetpoint sp_;
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  double speed_mm_s_ = 0.0;
  bool settled_ = true;
  bool holding_ = false;

  // Running plan: p = origin + u·along.x + P⊥(X(lateral_t)).
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d u_ = Eigen::Vector3d::UnitX();
  double along_target_mm_ = 0.0;
  jl::AxisState along_;
  bool along_done_ = true;
  bool lateral_ = false;
  jl::StopPlan stop_;
  double lateral_t_s_ = 0.0;

  bool pending_ = false;
  Eigen::Vector3d pending_target_ = Eigen::Vector3d::Zero();
  double pending_speed_mm_s_ = 0.0;
};

}  // namespace sonoservo::fw
