// Jerk-limited Cartesian path generator: limits on every step, straight lines from rest,
// time-optimal 1-D profiles against hand-computed values, retargeting while moving, hold().
//
// Default limits in these numbers: v = 50 mm/s, a = 500 mm/s², j = 5000 mm/s³. Note a²/j = 50
// mm/s = v: going from rest to full speed is a pure jerk triangle, 0.1 s up to a = 500 and 0.1 s
// back down, 0.2 s and v·0.2/2 = 5 mm; braking from full speed mirrors it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>

#include "motion/jerk_limited.hpp"

namespace sonoservo::fw {
namespace {

using V = Eigen::Vector3d;
constexpr double kDt = 1e-3;
constexpr double kRel = 1e-9;  // numerical tolerance on the limits, relative

/// Checks every step against the limits, on the generator's own v and a and on finite
/// differences of the setpoints (the bounds also hold between samples).
struct LimitCheck {
  PathLimits lim;
  PathSetpoint prev;
  double worst[5] = {0, 0, 0, 0, 0};  // |v|, |a|, |Δa|/dt, |Δp|/dt, |Δv|/dt, relative
  std::int64_t steps = 0;
  std::int64_t first_bad = -1;

  LimitCheck(const PathLimits& l, const PathSetpoint& start) : lim(l), prev(start) {}

  void operator()(const PathSetpoint& s, double dt) {
    const double r[5] = {
        s.velocity_mm_s.norm() / lim.v_max_mm_s,
        s.acceleration_mm_s2.norm() / lim.a_max_mm_s2,
        (s.acceleration_mm_s2 - prev.acceleration_mm_s2).norm() / dt / lim.j_max_mm_s3,
        (s.position_mm - prev.position_mm).norm() / dt / lim.v_max_mm_s,
        (s.velocity_mm_s - prev.velocity_mm_s).norm() / dt / lim.a_max_mm_s2,
    };
    for (int k = 0; k < 5; ++k) {
      worst[k] = std::max(worst[k], r[k]);
      if (r[k] > 1.0 + kRel && first_bad < 0) first_bad = steps;
    }
    prev = s;
    ++steps;
  }

  void expect_ok() const {
    EXPECT_LT(first_bad, 0) << "first step over a limit: " << first_bad;
    const char* names[5] = {"speed", "acceleration", "jerk", "Δp/dt", "Δv/dt"};
    for (int k = 0; k < 5; ++k) EXPECT_LE(worst[k], 1.0 + kRel) << names[k];
  }
};

double distance_from_line(const V& p, const V& a, const V& b) {
  const V u = (b - a).normalized();
  const V d = p - a;
  return (d - u * u.dot(d)).norm();
}

// --- 1-D building blocks -------------------------------------------------------------------

TEST(JerkLimited1D, RestToRestLongMoveHandComputed) {
  // 100 mm from rest: 0.2 s and 5 mm to reach 50 mm/s, 0.2 s and 5 mm to stop, 90 mm cruise
  // at 50 mm/s = 1.8 s. Total 2.2 s.
  const jl::AxisPlan plan = jl::plan_to_position({}, 100.0, 50.0, 500.0, 5000.0);
  EXPECT_TRUE(plan.reaches_target);
  EXPECT_NEAR(plan.profile.duration_s(), 2.2, 1e-12);
  const jl::AxisState s01 = plan.profile.at({}, 0.1);
  // t = 0.1: a = j·t = 500, v = j·t²/2 = 25, x = j·t³/6 = 0.8333…
  EXPECT_NEAR(s01.a, 500.0, 1e-9);
  EXPECT_NEAR(s01.v, 25.0, 1e-9);
  EXPECT_NEAR(s01.x, 5000.0 * 1e-3 / 6.0, 1e-12);
  const jl::AxisState s10 = plan.profile.at({}, 1.0);
  EXPECT_NEAR(s10.x, 5.0 + 0.8 * 50.0, 1e-9);  // 45 mm
  EXPECT_NEAR(s10.v, 50.0, 1e-12);
  const jl::AxisState end = plan.profile.at({}, 2.2);
  EXPECT_NEAR(end.x, 100.0, 1e-9);
  EXPECT_NEAR(end.v, 0.0, 1e-9);
  EXPECT_NEAR(end.a, 0.0, 1e-9);
}

TEST(JerkLimited1D, RestToRestShortMoveHandComputed) {
  // 1 mm: no cruise, no acceleration plateau: four jerk segments of T/4, D = j·T³/32, so
  // T = (32·1/5000)^(1/3) = 0.0064^(1/3) = 0.185664 s; peak v = j·(T/4)² = 10.772 mm/s.
  const jl::AxisPlan plan = jl::plan_to_position({}, 1.0, 50.0, 500.0, 5000.0);
  const double t = std::cbrt(32.0 / 5000.0);
  EXPECT_NEAR(t, 0.185664, 1e-6);
  EXPECT_NEAR(plan.profile.duration_s(), t, 1e-9);
  EXPECT_NEAR(plan.profile.at({}, t / 2.0).v, 5000.0 * (t / 4.0) * (t / 4.0), 1e-6);
  EXPECT_NEAR(plan.profile.at({}, t).x, 1.0, 1e-9);
}

TEST(JerkLimited1D, StopFromCruiseHandComputed) {
  // From 50 mm/s: 0.2 s, 5 mm. From 20 mm/s (< a²/j): peak deceleration √(v·j) = 316.2 mm/s²,
  // T = 2√(v/j) = 0.126491 s, distance v·T/2 = 1.264911 mm.
  const jl::AxisPlan fast = jl::plan_stop({0.0, 50.0, 0.0}, 500.0, 5000.0);
  EXPECT_NEAR(fast.profile.duration_s(), 0.2, 1e-12);
  EXPECT_NEAR(fast.profile.at({0.0, 50.0, 0.0}, 0.2).x, 5.0, 1e-12);
  const jl::AxisPlan slow = jl::plan_stop({0.0, 20.0, 0.0}, 500.0, 5000.0);
  EXPECT_NEAR(slow.profile.duration_s(), 0.126491, 1e-6);
  EXPECT_NEAR(slow.profile.at({0.0, 20.0, 0.0}, 1.0).x, 1.264911, 1e-6);
}

// --- 3-D generator ---------------------------------------------------------------------------

TEST(JerkLimited, FromRestStraightLineTimeOptimal) {
  // 100 mm along (0.6, 0.8, 0): the 1-D numbers above, along the line, on every step.
  const V start(1, 2, 3);
  const V goal = start + V(60, 80, 0);
  JerkLimitedPath g(PathLimits{}, start);
  ASSERT_EQ(g.retarget(goal), PathStatus::kOk);
  LimitCheck check(g.limits(), g.setpoint());
  const V u = (goal - start).normalized();
  double progress = 0.0;
  int settled_at = -1;
  for (int i = 1; i <= 3000; ++i) {
    const PathSetpoint& s = g.step(kDt);
    check(s, kDt);
    ASSERT_LT(distance_from_line(s.position_mm, start, goal), 1e-6) << i;
    const double along = u.dot(s.position_mm - start);
    ASSERT_GE(along, progress - 1e-12) << i;  // never goes back
    ASSERT_LE(along, 100.0 + 1e-9) << i;      // never passes the goal
    progress = along;
    if (i == 100) {
      EXPECT_NEAR(along, 5000.0 * 1e-3 / 6.0, 1e-9);  // j·t³/6 at t = 0.1
      EXPECT_NEAR(s.velocity_mm_s.norm(), 25.0, 1e-9);
      EXPECT_NEAR(s.acceleration_mm_s2.norm(), 500.0, 1e-9);
    }
    if (i == 1000) {
      EXPECT_NEAR(along, 45.0, 1e-9);
    }
    if (i == 2100) {
      EXPECT_NEAR(along, 100.0 - 5000.0 * 1e-3 / 6.0, 1e-9);  // mirror of t = 0.1
    }
    if (g.settled()) {
      settled_at = i;
      break;
    }
  }
  EXPECT_GE(settled_at, 2200);  // 2.2 s, to one sample (rounding of the last segment)
  EXPECT_LE(settled_at, 2201);
  EXPECT_EQ(g.setpoint().position_mm, goal);
  EXPECT_EQ(g.setpoint().velocity_mm_s, V::Zero());
  EXPECT_EQ(g.setpoint().acceleration_mm_s2, V::Zero());
  check.expect_ok();
}

/// Drives from rest to 20 mm along +x at full speed: at t = 0.5 s the setpoint is at x = 20 mm,
/// cruising at 50 mm/s (5 mm to get to speed, 0.3 s · 50 = 15 mm).
JerkLimitedPath cruising_along_x(double speed = 50.0) {
  JerkLimitedPath g;
  g.retarget(V(1000, 0, 0), speed);
  for (int i = 0; i < 500; ++i) g.step(kDt);
  return g;
}

TEST(JerkLimited, HoldFromFullSpeedStopsInAnalyticDistance) {
  JerkLimitedPath g = cruising_along_x();
  ASSERT_NEAR(g.setpoint().position_mm.x(), 20.0, 1e-9);
  ASSERT_NEAR(g.setpoint().velocity_mm_s.x(), 50.0, 1e-9);
  LimitCheck check(g.limits(), g.setpoint());
  g.hold();
  int steps = 0;
  double x = g.setpoint().position_mm.x();
  while (!g.settled() && steps < 1000) {
    const PathSetpoint& s = g.step(kDt);
    check(s, kDt);
    ++steps;
    ASSERT_GE(s.velocity_mm_s.x(), -1e-12);  // never reverses
    ASSERT_GE(s.position_mm.x(), x - 1e-12);
    x = s.position_mm.x();
  }
  // 5 mm in 0.2 s from 50 mm/s (the mirror of getting to speed).
  EXPECT_NEAR(g.setpoint().position_mm.x(), 25.0, 1e-9);
  EXPECT_GE(steps, 200);
  EXPECT_LE(steps, 201);
  EXPECT_TRUE(g.holding());
  EXPECT_EQ(g.target(), g.setpoint().position_mm);
  check.expect_ok();
}

TEST(JerkLimited, HoldFromSlowCruiseStopsInAnalyticDistance) {
  // Goal speed 20 mm/s: reaching it takes 2√(20/5000) = 0.126491 s and 1.264911 mm; stopping
  // mirrors it. At t = 0.5 s, x = 1.264911 + 20·(0.5 − 0.126491) = 8.735089; the stop ends at
  // 8.735089 + 1.264911 = 10 mm.
  JerkLimitedPath g = cruising_along_x(20.0);
  ASSERT_NEAR(g.setpoint().position_mm.x(), 8.735089, 1e-6);
  ASSERT_NEAR(g.setpoint().velocity_mm_s.norm(), 20.0, 1e-9);
  g.hold();
  int steps = 0;
  while (!g.settled() && steps < 1000) {
    ASSERT_GE(g.step(kDt).velocity_mm_s.x(), -1e-12);
    ++steps;
  }
  EXPECT_NEAR(g.setpoint().position_mm.x(), 10.0, 1e-9);
  EXPECT_EQ(steps, 127);  // ⌈126.491 ms⌉
}

TEST(JerkLimited, HoldWhileAcceleratingStopsInAnalyticDistance) {
  // From rest toward a far goal, hold at t = 0.05 s: v = j·t²/2 = 6.25, a = j·t = 250,
  // x = j·t³/6 = 0.1041667. Time-optimal stop: jerk −j for 0.1 s (a: 250 → −250, v stays 6.25,
  // Δx = 6.25·0.1 + 250·0.01/2 − 5000·0.001/6 = 1.0416667), then +j for 0.05 s (a → 0, v → 0,
  // Δx = 6.25·0.05 − 250·0.0025/2 + 5000·0.000125/6 = 0.1041667). Ends at x = 1.25 mm.
  JerkLimitedPath g;
  g.retarget(V(1000, 0, 0));
  for (int i = 0; i < 50; ++i) g.step(kDt);
  ASSERT_NEAR(g.setpoint().velocity_mm_s.x(), 6.25, 1e-9);
  ASSERT_NEAR(g.setpoint().acceleration_mm_s2.x(), 250.0, 1e-9);
  g.hold();
  int steps = 0;
  while (!g.settled() && steps < 1000) {
    ASSERT_GE(g.step(kDt).velocity_mm_s.x(), -1e-12);
    ++steps;
  }
  EXPECT_NEAR(g.setpoint().position_mm.x(), 1.25, 1e-9);
  EXPECT_GE(steps, 150);
  EXPECT_LE(steps, 151);
}

TEST(JerkLimited, GoalInsideBrakingDistanceMinimalOvershootNoRinging) {
  // Cruising at 50 mm/s at x = 20, goal x = 21. No trajectory can stop before x = 24.791667:
  // full braking ramps to −500 in 0.1 s (Δv = −25, Δx = 5 − 0.833333 = 4.166667) and holds −500
  // for 0.05 s to v = 0 (Δx = 25·0.05 − 500·0.0025/2 = 0.625). The generator must get there and
  // no further, then come back to 21 without passing it again.
  JerkLimitedPath g = cruising_along_x();
  g.retarget(V(21, 0, 0));
  LimitCheck check(g.limits(), g.setpoint());
  double max_x = 0.0;
  bool returning = false;
  double prev_x = g.setpoint().position_mm.x();
  int steps = 0;
  while (!g.settled() && steps < 5000) {
    const PathSetpoint& s = g.step(kDt);
    check(s, kDt);
    ++steps;
    const double x = s.position_mm.x();
    max_x = std::max(max_x, x);
    if (x < prev_x - 1e-12) returning = true;
    if (returning) {
      ASSERT_LE(x, prev_x + 1e-12) << "moved forward again at step " << steps;
      ASSERT_GE(x, 21.0 - 1e-9) << "passed the goal on the way back";
    }
    prev_x = x;
  }
  EXPECT_GE(max_x, 24.791667 - 1e-6);
  EXPECT_LE(max_x, 24.791667 + 1e-3);
  EXPECT_TRUE(g.settled());
  EXPECT_EQ(g.setpoint().position_mm, V(21, 0, 0));
  check.expect_ok();
}

TEST(JerkLimited, RetargetAheadKeepsFullSpeed) {
  JerkLimitedPath g = cruising_along_x();
  g.retarget(V(300, 0, 0));
  EXPECT_FALSE(g.blending());
  for (int i = 0; i < 1000; ++i) {
    const PathSetpoint& s = g.step(kDt);
    ASSERT_NEAR(s.velocity_mm_s.x(), 50.0, 1e-9) << i;
    ASSERT_NEAR(s.position_mm.y(), 0.0, 1e-12);
  }
}

TEST(JerkLimited, RightAngleRetargetBendsWithoutStopping) {
  // Cruising along +x at 50 mm/s, a goal 100 mm to the side: the x motion brakes while the y
  // motion starts at once; speed dips during the turn but never to zero; v is continuous
  // (checked by Δv/dt).
  JerkLimitedPath g = cruising_along_x();
  const V p0 = g.setpoint().position_mm;
  const V goal = p0 + V(0, 100, 0);
  g.retarget(goal);
  EXPECT_TRUE(g.blending());
  EXPECT_FALSE(g.retarget_pending());
  LimitCheck check(g.limits(), g.setpoint());
  double min_speed = 1e9;
  double max_dx = 0.0;
  int steps = 0;
  while (!g.settled() && steps < 5000) {
    const PathSetpoint& s = g.step(kDt);
    check(s, kDt);
    ++steps;
    if (g.blending()) min_speed = std::min(min_speed, s.velocity_mm_s.norm());
    max_dx = std::max(max_dx, s.position_mm.x() - p0.x());
    if (steps == 20) {
      EXPECT_GT(s.velocity_mm_s.y(), 0.5);  // turning from the start
    }
  }
  std::printf("right-angle turn: min speed %.3f mm/s, x excursion %.3f mm, %d ms\n", min_speed,
              max_dx, steps);
  EXPECT_GT(min_speed, 25.0);  // 33.3 at these limits
  EXPECT_LT(max_dx, 6.5);      // 5.77: braking at 1/√2 of the limits
  EXPECT_EQ(g.setpoint().position_mm, goal);
  EXPECT_LT(steps, 2400);  // 2.23 s
  check.expect_ok();
}

TEST(JerkLimited, PerGoalSpeedLimit) {
  JerkLimitedPath g;
  g.retarget(V(0, 0, 30), 10.0);
  double vmax = 0.0;
  for (int i = 0; i < 5000 && !g.settled(); ++i)
    vmax = std::max(vmax, g.step(kDt).velocity_mm_s.norm());
  EXPECT_TRUE(g.settled());
  EXPECT_NEAR(vmax, 10.0, 1e-9);
  // Lowered while cruising at 50: slows down to 10 within the limits and keeps going.
  JerkLimitedPath h = cruising_along_x();
  h.retarget(V(1000, 0, 0), 10.0);
  LimitCheck check(h.limits(), h.setpoint());
  for (int i = 0; i < 400; ++i) check(h.step(kDt), kDt);
  EXPECT_NEAR(h.setpoint().velocity_mm_s.x(), 10.0, 1e-9);
  check.expect_ok();
  // Above v_max means v_max.
  JerkLimitedPath k;
  k.retarget(V(0, 100, 0), 1e6);
  for (int i = 0; i < 1000; ++i) k.step(kDt);
  EXPECT_NEAR(k.setpoint().velocity_mm_s.norm(), 50.0, 1e-9);
}

/// Random retargeting: 2–25 Hz goals anywhere in a 200 mm cube and small nudges, random goal
/// speeds, occasional hold(), jittered dt. Returns the longest time a retarget was pending.
double random_run(std::uint64_t seed, const PathLimits& lim, int steps, double dt_lo,
                  double dt_hi) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  JerkLimitedPath g(lim);
  LimitCheck check(lim, g.setpoint());
  double t = 0.0;
  double next_goal = 0.0;
  double pending_since = -1.0;
  double longest_pending = 0.0;
  const double reach = 0.03 * lim.v_max_mm_s;  // nudges of up to ~1.5 mm at 50 mm/s
  for (int i = 0; i < steps; ++i) {
    if (t >= next_goal) {
      const auto kind = rng() % 10;
      if (kind == 0) {
        g.hold();
      } else if (kind < 4) {
        g.retarget(g.setpoint().position_mm + reach * V(u(rng), u(rng), u(rng)));
      } else {
        const V goal = 100.0 * V(u(rng), u(rng), u(rng));
        g.retarget(goal, kind < 6 ? lim.v_max_mm_s * (0.1 + 0.9 * unit(rng)) : lim.v_max_mm_s);
      }
      next_goal = t + 0.04 + 0.46 * unit(rng);  // 2–25 Hz
    }
    const double dt = dt_lo + (dt_hi - dt_lo) * unit(rng);
    check(g.step(dt), dt);
    t += dt;
    if (g.retarget_pending()) {
      if (pending_since < 0.0) pending_since = t;
      longest_pending = std::max(longest_pending, t - pending_since);
    } else {
      pending_since = -1.0;
    }
  }
  check.expect_ok();
  return longest_pending;
}

/// Longest a lateral part can run: phase A (≤ a/j) plus braking ‖v_f‖ ≤ v + a²/(2j) at 1/√2 of
/// a and j.
double lateral_bound_s(const PathLimits& l) {
  const double k = JerkLimitedPath::kLateralBrakeShare;
  const double vf = l.v_max_mm_s + l.a_max_mm_s2 * l.a_max_mm_s2 / (2.0 * l.j_max_mm_s3);
  const double brake = std::max(vf / (k * l.a_max_mm_s2) + l.a_max_mm_s2 / l.j_max_mm_s3,
                                2.0 * std::sqrt(vf / (k * l.j_max_mm_s3)));
  return l.a_max_mm_s2 / l.j_max_mm_s3 + brake;
}

TEST(JerkLimited, RandomRetargetingNeverExceedsLimits) {
  const PathLimits lim;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    SCOPED_TRACE(seed);
    const double pending = random_run(seed, lim, 20000, 0.9e-3, 1.1e-3);
    EXPECT_LE(pending, lateral_bound_s(lim) + 2e-3);
  }
}

TEST(JerkLimited, RandomRetargetingLongAndShortSteps) {
  // dt from 50 µs to 20 ms: the bounds hold whatever the step.
  for (std::uint64_t seed = 100; seed < 104; ++seed) {
    std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
    SCOPED_TRACE(seed);
    random_run(seed, PathLimits{}, 10000, 5e-5, 2e-2);
  }
}

TEST(JerkLimited, RandomRetargetingRandomLimits) {
  for (std::uint64_t seed = 200; seed < 216; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    PathLimits lim;
    lim.v_max_mm_s = 5.0 + 195.0 * unit(rng);
    lim.a_max_mm_s2 = 50.0 + 4950.0 * unit(rng);
    lim.j_max_mm_s3 = 500.0 + 1e5 * unit(rng);
    std::printf("seed %llu: v %.1f a %.1f j %.1f\n", static_cast<unsigned long long>(seed),
                lim.v_max_mm_s, lim.a_max_mm_s2, lim.j_max_mm_s3);
    SCOPED_TRACE(seed);
    const double pending = random_run(seed, lim, 10000, 0.9e-3, 1.1e-3);
    EXPECT_LE(pending, lateral_bound_s(lim) + 2e-3);
  }
}

/// Random history (retargets at 3–25 Hz, up to 60 mm away), ending while moving.
JerkLimitedPath random_history(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  JerkLimitedPath g;
  double t = 0.0;
  double next_goal = 0.0;
  const int steps = 300 + static_cast<int>(rng() % 3000);
  for (int i = 0; i < steps; ++i) {
    if (t >= next_goal) {
      g.retarget(g.setpoint().position_mm + 60.0 * V(u(rng), u(rng), u(rng)));
      next_goal = t + 0.04 + 0.26 * unit(rng);
    }
    g.step(kDt);
    t += kDt;
  }
  return g;
}

TEST(JerkLimited, ConvergesWithoutOscillatingAfterAnyHistory) {
  // After any history, a last goal 0–30 mm away: the generator settles exactly on it, v and a
  // zero, within a bounded time, and the distance to the goal has at most one local minimum
  // (hysteresis 0.05 mm) before the final approach: it may swing past a goal that is inside its
  // braking distance once, but never rings. Goals ≥ 12 mm away (beyond any braking distance
  // here) are not passed at all: once within 2 mm, the distance never grows by 0.05 mm.
  constexpr std::uint64_t kSeed = 31;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int swings = 0;
  constexpr int kRuns = 200;
  for (int run = 0; run < kRuns; ++run) {
    SCOPED_TRACE(run);
    JerkLimitedPath g = random_history(rng);
    const double dist = 30.0 * (0.5 + 0.5 * u(rng));
    const V goal = g.setpoint().position_mm + dist * V(u(rng), u(rng), u(rng)).normalized();
    g.retarget(goal);
    LimitCheck check(g.limits(), g.setpoint());
    double lo = 1e9;
    double hi = 0.0;
    bool falling = false;
    int minima = 0;
    double running_min = 1e9;
    double worst_rise_near = 0.0;
    int steps = 0;
    while (!g.settled() && steps < 10000) {
      const PathSetpoint& s = g.step(kDt);
      check(s, kDt);
      ++steps;
      const double d = (s.position_mm - goal).norm();
      if (falling) {
        lo = std::min(lo, d);
        if (d > lo + 0.05) {
          ++minima;
          falling = false;
          hi = d;
        }
      } else {
        hi = std::max(hi, d);
        if (d < hi - 0.05) {
          falling = true;
          lo = d;
        }
      }
      running_min = std::min(running_min, d);
      if (running_min < 2.0) worst_rise_near = std::max(worst_rise_near, d - running_min);
    }
    swings += minima;
    ASSERT_TRUE(g.settled());
    EXPECT_LT((g.setpoint().position_mm - goal).norm(), 1e-3);
    EXPECT_EQ(g.setpoint().velocity_mm_s, V::Zero());
    EXPECT_EQ(g.setpoint().acceleration_mm_s2, V::Zero());
    // Pending + lateral part + a 1-D move of ≤ 30 mm (+ up to 12 mm of swing) at 50 mm/s.
    EXPECT_LT(steps * kDt, 2.0 * lateral_bound_s(g.limits()) + 42.0 / 50.0 + 0.4);
    EXPECT_LE(minima, 1);
    if (dist >= 12.0) {
      EXPECT_LE(worst_rise_near, 0.05) << "passed a goal " << dist << " mm away";
    }
    check.expect_ok();
  }
  std::printf("runs with one swing past the goal: %d of %d\n", swings, kRuns);
}

TEST(JerkLimited, StraightLineFromRestAfterAnyHistory) {
  constexpr std::uint64_t kSeed = 47;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int run = 0; run < 40; ++run) {
    SCOPED_TRACE(run);
    JerkLimitedPath g = random_history(rng);
    g.hold();
    for (int i = 0; i < 1000 && !g.settled(); ++i) g.step(kDt);
    ASSERT_TRUE(g.settled());
    const V start = g.setpoint().position_mm;
    const V goal = start + 80.0 * V(u(rng), u(rng), u(rng));
    g.retarget(goal, 5.0 + 45.0 * (0.5 + 0.5 * u(rng)));
    double worst = 0.0;
    for (int i = 0; i < 40000 && !g.settled(); ++i) {
      worst = std::max(worst, distance_from_line(g.step(kDt).position_mm, start, goal));
    }
    EXPECT_TRUE(g.settled());
    EXPECT_LT(worst, 1e-6);
  }
}

TEST(JerkLimited, SameGoalAgainIsNoOp) {
  JerkLimitedPath g = cruising_along_x();
  const PathSetpoint before = g.setpoint();
  EXPECT_EQ(g.retarget(V(1000, 0, 0)), PathStatus::kOk);
  EXPECT_EQ(g.setpoint().velocity_mm_s, before.velocity_mm_s);
  EXPECT_FALSE(g.blending());
}

TEST(JerkLimited, InvalidInputIgnored) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  JerkLimitedPath g = cruising_along_x();
  EXPECT_EQ(g.retarget(V(nan, 0, 0)), PathStatus::kInvalidTarget);
  EXPECT_EQ(g.retarget(V(0, 0, 0), 0.0), PathStatus::kInvalidSpeed);
  EXPECT_EQ(g.retarget(V(0, 0, 0), -5.0), PathStatus::kInvalidSpeed);
  EXPECT_EQ(g.retarget(V(0, 0, 0), nan), PathStatus::kInvalidSpeed);
  EXPECT_EQ(g.target(), V(1000, 0, 0));
  const PathSetpoint before = g.setpoint();
  g.step(0.0);
  g.step(-1e-3);
  g.step(nan);
  EXPECT_EQ(g.setpoint().position_mm, before.position_mm);
  EXPECT_EQ(g.reset(V(0, nan, 0)), PathStatus::kInvalidTarget);
  EXPECT_EQ(g.setpoint().position_mm, before.position_mm);

  PathLimits bad;
  bad.j_max_mm_s3 = 0.0;
  EXPECT_FALSE(JerkLimitedPath::limits_valid(bad));
  JerkLimitedPath b(bad, V(1, 2, 3));
  EXPECT_EQ(b.retarget(V(0, 0, 0)), PathStatus::kInvalidLimits);
  EXPECT_EQ(b.step(kDt).position_mm, V(1, 2, 3));
}

TEST(JerkLimited, ResetStopsAtNewPosition) {
  JerkLimitedPath g = cruising_along_x();
  ASSERT_EQ(g.reset(V(5, 6, 7)), PathStatus::kOk);
  EXPECT_TRUE(g.settled());
  EXPECT_EQ(g.setpoint().velocity_mm_s, V::Zero());
  EXPECT_EQ(g.step(kDt).position_mm, V(5, 6, 7));
  EXPECT_EQ(g.target(), V(5, 6, 7));
}

}  // namespace
}  // namespace sonoservo::fw
