// B-mode image alignment (host/src/world/bmode_align.hpp): the simulated dots lie where the
// wires cross the image plane; an in-plane rotation of the robot probe does not read as a shift;
// in a closed loop (the correction added to the goal) a constant goal bias is removed from noisy
// dots while the servo error alone leaves the correction at zero; no dots or non-finite input
// change nothing; the clamp holds. Then the lock-step run: with the freehand probe's ultrasound
// calibration 1.5 mm off, B-mode alignment reduces the RMS error and the in-plane bias.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "board/board_loader.hpp"
#include "world/bmode_align.hpp"
#include "world/following.hpp"

namespace sonoservo::world {
namespace {

using Iso = Eigen::Isometry3d;

constexpr double kDeg = std::numbers::pi / 180.0;

// The robot probe 100 mm across from the freehand one, facing it (the following scene's T_FR).
Iso t_f_r() {
  Iso T = Iso::Identity();
  T.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.0, 0.0, 100.0);
  return T;
}

Iso about_y(double rad) {
  Iso T = Iso::Identity();
  T.linear() = Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return T;
}

// The freehand probe scanning over the phantom (lateral ±20 mm, elevation ±10 mm).
Iso freehand_at(double t_s) {
  Iso T = Iso::Identity();
  T.translation() = Eigen::Vector3d(20.0 * std::sin(0.3 * t_s), 10.0 * std::sin(0.6 * t_s), 0.0);
  return T;
}

struct LoopResult {
  Eigen::Vector3d correction = Eigen::Vector3d::Zero();
  std::size_t used = 0;
  std::size_t images = 0;
};

// The follower's loop without the robot: goal = desired + bias + correction (in the desired
// probe frame, which is the goal frame here), actual = goal + servo error, the actual probe
// rotated in its plane by `tilt_rad`.
LoopResult closed_loop(const BmodeOptions& opt, const Eigen::Vector3d& bias_mm, double lag_mm,
                       double tilt_rad, double duration_s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const std::vector<BmodeWire> wires = bmode_phantom_wires(Iso::Identity(), opt);
  BmodeAligner a(opt);
  const double dt = 1.0 / opt.image_rate_hz;
  LoopResult r;
  const auto steps = static_cast<int>(std::lround(duration_s / dt));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * dt;
    const Iso T_B_F = freehand_at(t);
    const Iso des = T_B_F * t_f_r();
    const Eigen::Vector3d goal = des * (bias_mm + a.correction());
    // A lag that changes with the motion, as the path's would.
    const Eigen::Vector3d lag =
        lag_mm * Eigen::Vector3d(std::cos(0.3 * t), 0.5 * std::sin(0.6 * t), std::sin(0.9 * t));
    Iso act = des * about_y(tilt_rad * std::sin(0.2 * t));
    act.translation() = goal + des.linear() * lag;
    const Eigen::Vector3d servo = act.linear().transpose() * (act.translation() - goal);
    const std::vector<BmodeDot> robot = simulate_bmode_dots(wires, act, opt, rng);
    const std::vector<BmodeDot> pred =
        predict_robot_dots(simulate_bmode_dots(wires, T_B_F, opt, rng), t_f_r());
    a.update(robot, pred, servo, dt, des.linear().transpose() * act.linear());
    ++r.images;
  }
  r.correction = a.correction();
  r.used = a.used();
  return r;
}

TEST(BmodeAlign, SimulatedDotsLieOnTheWiresInsideTheField) {
  BmodeOptions opt;
  opt.lateral_noise_mm = 0.0;
  opt.axial_noise_mm = 0.0;
  const std::vector<BmodeWire> wires = bmode_phantom_wires(Iso::Identity(), opt);
  std::mt19937_64 rng(1);
  Iso P = Iso::Identity();
  P.translation() = Eigen::Vector3d(5.0, 3.0, 0.0);
  const std::vector<BmodeDot> dots = simulate_bmode_dots(wires, P, opt, rng);
  ASSERT_GE(dots.size(), 3U);  // wires 12 mm apart, a 38 mm wide image
  for (const BmodeDot& d : dots) {
    EXPECT_LE(std::abs(d.x()), opt.half_width_mm);
    EXPECT_GE(d.y(), 0.0);
    EXPECT_LE(d.y(), opt.depth_mm);
    const Eigen::Vector3d p = P * Eigen::Vector3d(d.x(), 0.0, d.y());
    double nearest = std::numeric_limits<double>::infinity();
    for (const BmodeWire& w : wires) {
      const Eigen::Vector3d r = p - w.point_mm;
      nearest = std::min(nearest, (r - r.dot(w.direction) * w.direction).norm());
    }
    EXPECT_LT(nearest, 1e-9);
  }
  // Far off to the side, nothing is in the field.
  P.translation() = Eigen::Vector3d(200.0, 0.0, 0.0);
  EXPECT_TRUE(simulate_bmode_dots(wires, P, opt, rng).empty());
}

TEST(BmodeAlign, InPlaneRotationIsNotReadAsAShift) {
  BmodeOptions opt;
  opt.lateral_noise_mm = 0.0;
  opt.axial_noise_mm = 0.0;
  const std::vector<BmodeWire> wires = bmode_phantom_wires(Iso::Identity(), opt);
  std::mt19937_64 rng(2);
  const Iso T_B_F = freehand_at(1.0);
  const Iso des = T_B_F * t_f_r();
  Iso act = des * about_y(1.0 * kDeg);
  act.translation() += des.linear() * Eigen::Vector3d(0.4, 0.0, -0.3);  // the error to find
  BmodeAligner a(opt);
  const BmodeAligner::Update u =
      a.update(simulate_bmode_dots(wires, act, opt, rng),
               predict_robot_dots(simulate_bmode_dots(wires, T_B_F, opt, rng), t_f_r()),
               Eigen::Vector3d::Zero(), 0.04);
  ASSERT_TRUE(u.used);
  // actual − desired in the actual probe's frame.
  const Eigen::Vector3d e = act.linear().transpose() * (act.translation() - des.translation());
  std::printf("pairs %zu, error (%.4f, %.4f) mm, rotation %.4f deg\n", u.pairs,
              u.probe_error_mm.x(), u.probe_error_mm.y(), u.rotation_rad / kDeg);
  EXPECT_NEAR(u.probe_error_mm.x(), e.x(), 1e-6);
  EXPECT_NEAR(u.probe_error_mm.y(), e.z(), 1e-6);
  EXPECT_NEAR(std::abs(u.rotation_rad), 1.0 * kDeg, 1e-6);
}

TEST(BmodeAlign, ConstantBiasIsRemovedFromNoisyDots) {
  const std::uint64_t seed = 0xB30D'0001;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const BmodeOptions opt;
  const Eigen::Vector3d bias(1.2, 0.7, -0.9);  // y (elevation) is not seen
  const LoopResult r = closed_loop(opt, bias, 1.0, 0.5 * kDeg, 20.0, seed);
  std::printf("correction (%.3f, %.3f, %.3f) mm from %zu of %zu image pairs\n", r.correction.x(),
              r.correction.y(), r.correction.z(), r.used, r.images);
  EXPECT_GT(r.used, r.images * 9 / 10);
  EXPECT_NEAR(r.correction.x(), -bias.x(), 0.1);
  EXPECT_NEAR(r.correction.z(), -bias.z(), 0.1);
  EXPECT_NEAR(r.correction.y(), 0.0, 0.1);
}

TEST(BmodeAlign, ServoErrorAloneGivesNoCorrection) {
  const std::uint64_t seed = 0xB30D'0002;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const LoopResult r =
      closed_loop(BmodeOptions{}, Eigen::Vector3d::Zero(), 1.5, 0.5 * kDeg, 20.0, seed);
  std::printf("correction (%.3f, %.3f, %.3f) mm from %zu image pairs\n", r.correction.x(),
              r.correction.y(), r.correction.z(), r.used);
  EXPECT_GT(r.used, r.images * 9 / 10);
  // What is left: the integrator's noise (about 0.03 mm) and the wires' 3° tilt reading the
  // 0.75 mm elevation lag as up to 0.04 mm lateral.
  EXPECT_LT(r.correction.norm(), 0.12);
}

TEST(BmodeAlign, TheClampHolds) {
  const std::uint64_t seed = 0xB30D'0003;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  BmodeOptions opt;
  opt.max_correction_mm = 1.0;
  const LoopResult r = closed_loop(opt, Eigen::Vector3d(2.0, 0.0, 1.5), 0.5, 0.0, 15.0, seed);
  std::printf("correction %.4f mm\n", r.correction.norm());
  EXPECT_LE(r.correction.norm(), 1.0 + 1e-9);
  EXPECT_GT(r.correction.norm(), 0.99);
}

TEST(BmodeAlign, NoDotsOrNonFiniteInputChangeNothing) {
  const std::uint64_t seed = 0xB30D'0004;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  BmodeOptions opt;
  std::mt19937_64 rng(seed);
  const std::vector<BmodeWire> wires = bmode_phantom_wires(Iso::Identity(), opt);
  const Iso T_B_F = freehand_at(2.0);
  const Iso des = T_B_F * t_f_r();
  Iso act = des;
  act.translation() += des.linear() * Eigen::Vector3d(0.8, 0.0, 0.5);
  const std::vector<BmodeDot> robot = simulate_bmode_dots(wires, act, opt, rng);
  const std::vector<BmodeDot> pred =
      predict_robot_dots(simulate_bmode_dots(wires, T_B_F, opt, rng), t_f_r());
  const Eigen::Vector3d servo = Eigen::Vector3d::Zero();
  const double nan = std::numeric_limits<double>::quiet_NaN();

  BmodeAligner a(opt);
  EXPECT_FALSE(a.update({}, pred, servo, 0.04).used);
  EXPECT_FALSE(a.update(robot, {}, servo, 0.04).used);
  EXPECT_FALSE(a.update(robot, pred, Eigen::Vector3d(nan, 0, 0), 0.04).used);
  EXPECT_FALSE(a.update(robot, pred, servo, nan).used);
  EXPECT_FALSE(a.update(robot, pred, servo, 0.0).used);
  EXPECT_FALSE(a.update(robot, pred, servo, -0.04).used);
  EXPECT_FALSE(a.update({BmodeDot(nan, 40.0)}, {BmodeDot(nan, nan)}, servo, 0.04).used);
  EXPECT_EQ(a.correction(), Eigen::Vector3d::Zero());
  EXPECT_EQ(a.used(), 0U);

  // NaN dots among good ones are dropped: the same update as without them.
  std::vector<BmodeDot> robot_nan = robot;
  std::vector<BmodeDot> pred_nan = pred;
  robot_nan.insert(robot_nan.begin(), BmodeDot(nan, 30.0));
  pred_nan.emplace_back(0.0, nan);
  BmodeAligner b(opt);
  const BmodeAligner::Update clean = a.update(robot, pred, servo, 0.04);
  const BmodeAligner::Update dirty = b.update(robot_nan, pred_nan, servo, 0.04);
  ASSERT_TRUE(clean.used);
  ASSERT_TRUE(dirty.used);
  EXPECT_EQ(clean.pairs, dirty.pairs);
  EXPECT_EQ(a.correction(), b.correction());
  EXPECT_TRUE(b.correction().allFinite());
  EXPECT_NEAR(clean.probe_error_mm.x(), 0.8, 0.5);
}

fw::Board arm5() {
  fw::Board b;
  std::string err;
  EXPECT_TRUE(fw::load_board(SONOSERVO_BOARDS_DIR "/arm5.yaml", b, err)) << err;
  return b;
}

// The lock-step run: the freehand probe's ultrasound calibration 1.5 mm off, with and without
// B-mode alignment; the statistics from 8 s (the correction has converged by then).
TEST(BmodeAlign, FollowingCorrectsTheCalibrationBias) {
  FollowingOptions o;
  o.duration_s = 20.0;
  o.settle_s = 8.0;
  o.us_calibration_mm = 1.5;
  o.seed = 3;
  std::printf("seed %llu\n", static_cast<unsigned long long>(o.seed));
  const fw::Board board = arm5();
  const FollowingResult plain = run_following(board, o);
  o.bmode = true;
  const FollowingResult bm = run_following(board, o);
  ASSERT_TRUE(plain.error.empty() && bm.error.empty()) << plain.error << bm.error;
  const auto in_plane = [](const FollowingResult& r) {
    return std::hypot(r.bias_mm.x(), r.bias_mm.z());
  };
  std::printf(
      "without: rms %.3f mm, bias (%.2f, %.2f, %.2f) mm; with B-mode: rms %.3f mm, bias (%.2f, "
      "%.2f, %.2f) mm, correction (%.2f, %.2f, %.2f) mm, %zu of %zu image pairs used, %.1f dots "
      "each\n",
      plain.rms_mm, plain.bias_mm.x(), plain.bias_mm.y(), plain.bias_mm.z(), bm.rms_mm,
      bm.bias_mm.x(), bm.bias_mm.y(), bm.bias_mm.z(), bm.bmode_correction_mm.x(),
      bm.bmode_correction_mm.y(), bm.bmode_correction_mm.z(), bm.bmode_used, bm.bmode_images,
      bm.bmode_dots_per_pair);
  EXPECT_EQ(plain.bmode_images, 0U);
  EXPECT_GT(bm.bmode_used, bm.bmode_images / 2);
  EXPECT_GT(in_plane(plain), 0.8);
  EXPECT_LT(in_plane(bm), 0.3 * in_plane(plain));
  EXPECT_LT(bm.rms_mm, 0.85 * plain.rms_mm);
  EXPECT_EQ(bm.goals_refused, 0U);
}

}  // namespace
}  // namespace sonoservo::world

TEST(BmodeAlign, ReferenceDropsTheLeadAndMovesWithTheVelocity) {
  sonoservo::world::BmodeReference ref;
  EXPECT_FALSE(ref.valid);
  const Eigen::Matrix3d R_goal =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  ref.set({10.0, 0.0, 5.0}, {2.0, 0.0, 0.0}, 0.5, 3.0, R_goal);
  EXPECT_TRUE(ref.valid);
  EXPECT_TRUE(ref.position_mm.isApprox(Eigen::Vector3d(9.0, 0.0, 5.0)));  // the lead removed
  // One second later the reference is at x = 11; a probe at x = 12 is 1 mm ahead, seen in a
  // probe frame turned 90° about z.
  const Eigen::Matrix3d R_B_P =
      Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d e = ref.servo_error({12.0, 0.0, 5.0}, R_B_P, 4.0);
  EXPECT_TRUE(e.isApprox(Eigen::Vector3d(0.0, -1.0, 0.0), 1e-12)) << e.transpose();
  EXPECT_TRUE(ref.goal_probe(R_B_P).isApprox(R_goal.transpose() * R_B_P));
}
