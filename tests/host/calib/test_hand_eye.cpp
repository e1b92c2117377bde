// Hand-eye AX = XB (host/src/calib/hand_eye.hpp): every method against the ground truth of
// seeded synthetic poses, the seed-001 noise level over 100 trials, and the degenerate inputs.
#include "calib/hand_eye.hpp"
#include "calib_test_support.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace {

using sonoservo::host::calib::test::gaussian3;
using sonoservo::host::calib::test::kAccuracyTrials;
using sonoservo::host::calib::test::rot_err_deg;
using sonoservo::host::calib::test::trans_err_mm;

using sonoservo::host::calib::exp_so3;
using sonoservo::host::calib::hand_eye;
using sonoservo::host::calib::hand_eye_eye_to_hand;
using sonoservo::host::calib::hand_eye_method_name;
using sonoservo::host::calib::hand_eye_spread;
using sonoservo::host::calib::HandEyeMethod;
using sonoservo::host::calib::HandEyeOptions;
using sonoservo::host::calib::HandEyeResult;
using sonoservo::host::calib::Iso3;
using sonoservo::host::calib::make_iso;
using sonoservo::host::calib::MotionPairs;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

constexpr std::array<HandEyeMethod, 4> kMethods = {
    HandEyeMethod::kTsaiLenz, HandEyeMethod::kParkMartin, HandEyeMethod::kDaniilidis,
    HandEyeMethod::kRefined};

/// Measurement noise, 3D RMS (per axis = value / sqrt 3).
struct Noise {
  double tracker_mm = 0.0;
  double tracker_deg = 0.0;
  double robot_mm = 0.0;
  double robot_deg = 0.0;
};

/// Seed 001: 0.23 mm RMS tracker position noise; 0.15 deg tracker rotation noise; a robot an
/// order of magnitude better.
constexpr Noise kSeedNoise{0.23, 0.15, 0.05, 0.02};

struct Scene {
  Iso3 x;  // T_gripper_camera
  Iso3 y;  // T_base_target
  std::vector<Iso3> base_gripper;
  std::vector<Iso3> camera_target;
};

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

Eigen::Matrix3d random_rotation(std::mt19937_64& rng, double max_deg) {
  std::uniform_real_distribution<double> a(0.0, max_deg * kDeg);
  return exp_so3(random_unit(rng) * a(rng));
}

/// A camera on the gripper looks at a fixed target from 350-450 mm; its orientation varies by
/// up to max_deg about random axes, its position by +-50 mm. Noise is added to the measured
/// rotation (right perturbation) and position.
Scene make_scene(std::mt19937_64& rng, int poses, double max_deg, const Noise& noise) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scene s;
  s.x = make_iso(random_rotation(rng, 180.0), Eigen::Vector3d(u(rng), u(rng), u(rng)) * 300.0);
  s.y = make_iso(random_rotation(rng, 180.0),
                 Eigen::Vector3d(800.0, 0.0, 300.0) + 100.0 * Eigen::Vector3d(u(rng), u(rng), 0));
  const Eigen::Matrix3d r0 = s.y.linear() * exp_so3(Eigen::Vector3d(kDeg * 180.0, 0.0, 0.0));
  for (int i = 0; i < poses; ++i) {
    const Eigen::Matrix3d rc = r0 * random_rotation(rng, max_deg);
    const double dist = 400.0 + 50.0 * u(rng);
    const Eigen::Vector3d tc = s.y.translation() - rc * Eigen::Vector3d(0.0, 0.0, dist) +
                               50.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Iso3 base_camera = make_iso(rc, tc);
    const Iso3 a = base_camera * s.x.inverse();
    const Iso3 b = base_camera.inverse() * s.y;
    s.base_gripper.push_back(make_iso(a.linear() * exp_so3(gaussian3(rng, noise.robot_deg * kDeg)),
                                      a.translation() + gaussian3(rng, noise.robot_mm)));
    s.camera_target.push_back(
        make_iso(b.linear() * exp_so3(gaussian3(rng, noise.tracker_deg * kDeg)),
                 b.translation() + gaussian3(rng, noise.tracker_mm)));
  }
  return s;
}

TEST(HandEye, NoiseFreeEveryMethodRecoversX) {
  constexpr std::uint64_t kSeed = 0x6a11d0e1ULL;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  std::mt19937_64 rng(kSeed);
  for (int trial = 0; trial < 5; ++trial) {
    const Scene s = make_scene(rng, 12, 30.0, Noise{});
    for (const MotionPairs pairs : {MotionPairs::kAllPairs, MotionPairs::kConsecutive}) {
      HandEyeOptions opt;
      opt.pairs = pairs;
      opt.min_motion_deg = 0.0;  // count every motion
      for (const HandEyeMethod m : kMethods) {
        const HandEyeResult r = hand_eye(s.base_gripper, s.camera_target, m, opt);
        ASSERT_TRUE(r.ok) << r.error;
        EXPECT_EQ(r.method, m);
        EXPECT_LT(rot_err_deg(r.x, s.x), 1e-6) << hand_eye_method_name(m);
        EXPECT_LT(trans_err_mm(r.x, s.x), 1e-5) << hand_eye_method_name(m);
        EXPECT_LT(r.rotation_residual_deg, 1e-6);
        EXPECT_LT(r.translation_residual_mm, 1e-5);
        EXPECT_EQ(r.motions, pairs == MotionPairs::kAllPairs ? 66U : 11U);
        EXPECT_GT(r.axis_spread_deg, 20.0);
      }
    }
  }
}

TEST(HandEye, EyeToHandRecoversBaseTracker) {
  constexpr std::uint64_t kSeed = 0xe7e2ULL;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Iso3 base_tracker =
      make_iso(random_rotation(rng, 180.0), Eigen::Vector3d(900.0, -200.0, 500.0));
  const Iso3 gripper_marker =
      make_iso(random_rotation(rng, 180.0), Eigen::Vector3d(10.0, 40.0, 120.0));
  std::vector<Iso3> base_gripper;
  std::vector<Iso3> tracker_marker;
  for (int i = 0; i < 10; ++i) {
    const Iso3 a =
        make_iso(random_rotation(rng, 35.0), Eigen::Vector3d(500.0, 0.0, 300.0) +
                                                 80.0 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    base_gripper.push_back(a);
    tracker_marker.push_back(base_tracker.inverse() * a * gripper_marker);
  }
  for (const HandEyeMethod m : kMethods) {
    const HandEyeResult r = hand_eye_eye_to_hand(base_gripper, tracker_marker, m);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_LT(rot_err_deg(r.x, base_tracker), 1e-6) << hand_eye_method_name(m);
    EXPECT_LT(trans_err_mm(r.x, base_tracker), 1e-5) << hand_eye_method_name(m);
  }
}

struct Stats {
  double sum_r = 0.0, sum_r2 = 0.0, sum_t = 0.0, sum_t2 = 0.0;
  int n = 0;
  void add(double r, double t) {
    sum_r += r;
    sum_r2 += r * r;
    sum_t += t;
    sum_t2 += t * t;
    ++n;
  }
  [[nodiscard]] double mean_r() const { return sum_r / n; }
  [[nodiscard]] double rms_r() const { return std::sqrt(sum_r2 / n); }
  [[nodiscard]] double mean_t() const { return sum_t / n; }
  [[nodiscard]] double rms_t() const { return std::sqrt(sum_t2 / n); }
};

TEST(HandEye, SeedNoiseHundredTrialsRefinedBeatsClosedForms) {
  constexpr std::uint64_t kSeed = 20261213ULL;
  constexpr int kTrials = kAccuracyTrials;
  constexpr int kPoses = 15;
  std::printf(
      "seed %llu, %d trials, %d poses, rotations up to 30 deg, tracker noise %.2f mm / "
      "%.2f deg RMS, robot %.2f mm / %.2f deg RMS\n",
      static_cast<unsigned long long>(kSeed), kTrials, kPoses, kSeedNoise.tracker_mm,
      kSeedNoise.tracker_deg, kSeedNoise.robot_mm, kSeedNoise.robot_deg);
  std::mt19937_64 rng(kSeed);
  std::array<Stats, 4> all{};
  std::array<Stats, 4> consecutive{};
  HandEyeOptions consec;
  consec.pairs = MotionPairs::kConsecutive;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Scene s = make_scene(rng, kPoses, 30.0, kSeedNoise);
    for (std::size_t k = 0; k < kMethods.size(); ++k) {
      const HandEyeResult r = hand_eye(s.base_gripper, s.camera_target, kMethods[k]);
      ASSERT_TRUE(r.ok) << r.error;
      all[k].add(rot_err_deg(r.x, s.x), trans_err_mm(r.x, s.x));
      // kRefined fits poses, not motions: the pairing only changes its starting point.
      if (kMethods[k] == HandEyeMethod::kRefined) continue;
      const HandEyeResult c = hand_eye(s.base_gripper, s.camera_target, kMethods[k], consec);
      ASSERT_TRUE(c.ok) << c.error;
      consecutive[k].add(rot_err_deg(c.x, s.x), trans_err_mm(c.x, s.x));
    }
  }
  std::printf("%-12s %-11s %10s %10s %10s %10s %12s\n", "method", "pairs", "mean[deg]", "rms[deg]",
              "mean[mm]", "rms[mm]", "rms/refined");
  const Stats& ref = all[3];
  for (std::size_t k = 0; k < kMethods.size(); ++k) {
    for (int p = 0; p < (kMethods[k] == HandEyeMethod::kRefined ? 1 : 2); ++p) {
      const Stats& st = p == 0 ? all[k] : consecutive[k];
      std::printf("%-12s %-11s %10.4f %10.4f %10.4f %10.4f %5.2f / %4.2f\n",
                  hand_eye_method_name(kMethods[k]), p == 0 ? "all" : "consecutive", st.mean_r(),
                  st.rms_r(), st.mean_t(), st.rms_t(), st.rms_r() / ref.rms_r(),
                  st.rms_t() / ref.rms_t());
    }
  }
  for (std::size_t k = 0; k < kMethods.size(); ++k) {
    EXPECT_LT(all[k].rms_r(), 0.5) << hand_eye_method_name(kMethods[k]);
    EXPECT_LT(all[k].rms_t(), 2.0) << hand_eye_method_name(kMethods[k]);
    // The refinement is no worse than any closed form (2 % margin), all pairs or consecutive.
    EXPECT_LE(ref.rms_r(), 1.02 * all[k].rms_r()) << hand_eye_method_name(kMethods[k]);
    EXPECT_LE(ref.rms_t(), 1.02 * all[k].rms_t()) << hand_eye_method_name(kMethods[k]);
    if (kMethods[k] == HandEyeMethod::kRefined) continue;
    EXPECT_LE(ref.rms_r(), 1.02 * consecutive[k].rms_r()) << hand_eye_method_name(kMethods[k]);
    EXPECT_LE(ref.rms_t(), 1.02 * consecutive[k].rms_t()) << hand_eye_method_name(kMethods[k]);
    EXPECT_LT(consecutive[k].rms_r(), 0.5) << hand_eye_method_name(kMethods[k]);
    EXPECT_LT(consecutive[k].rms_t(), 2.5) << hand_eye_method_name(kMethods[k]);
  }
}

TEST(HandEye, SpreadIsZeroWithoutNoiseAndGrowsWithAWrongX) {
  constexpr std::uint64_t kSeed = 0x5b7eadULL;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  std::mt19937_64 rng(kSeed);
  const Scene clean = make_scene(rng, 12, 30.0, Noise{});
  const auto exact = hand_eye_spread(clean.x, clean.base_gripper, clean.camera_target);
  ASSERT_TRUE(exact.ok) << exact.error;
  EXPECT_LT(exact.position_max_mm, 1e-9);
  EXPECT_LT(exact.rotation_max_deg, 1e-6);
  EXPECT_LT(trans_err_mm(exact.mean_base_target, clean.y), 1e-9);

  const Scene noisy = make_scene(rng, 12, 30.0, kSeedNoise);
  const HandEyeResult r = hand_eye(noisy.base_gripper, noisy.camera_target);
  ASSERT_TRUE(r.ok) << r.error;
  const auto good = hand_eye_spread(r.x, noisy.base_gripper, noisy.camera_target);
  Iso3 wrong = r.x;
  wrong.translation() += Eigen::Vector3d(3.0, 0.0, 0.0);
  const auto bad = hand_eye_spread(wrong, noisy.base_gripper, noisy.camera_target);
  ASSERT_TRUE(good.ok && bad.ok);
  std::printf(
      "spread: calibrated rms %.3f mm (std %.3f %.3f %.3f) %.3f deg; X off by 3 mm: rms "
      "%.3f mm\n",
      good.position_rms_mm, good.position_std_mm.x(), good.position_std_mm.y(),
      good.position_std_mm.z(), good.rotation_rms_deg, bad.position_rms_mm);
  EXPECT_GT(good.position_rms_mm, 0.05);
  EXPECT_LT(good.position_rms_mm, 1.0);
  EXPECT_LT(good.rotation_rms_deg, 0.5);
  EXPECT_LE(good.position_mean_mm, good.position_rms_mm);
  EXPECT_LE(good.position_rms_mm, good.position_max_mm);
  EXPECT_GT(bad.position_rms_mm, 2.0 * good.position_rms_mm);

  const std::vector<Iso3> one(1, Iso3::Identity());
  const auto mismatch = hand_eye_spread(r.x, noisy.base_gripper, one);
  EXPECT_FALSE(mismatch.ok);
  EXPECT_NE(mismatch.error.find("same non-zero number"), std::string::npos) << mismatch.error;
}

TEST(HandEye, DegenerateInputsAreRejected) {
  constexpr std::uint64_t kSeed = 0xde9ULL;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  std::mt19937_64 rng(kSeed);
  const Scene s = make_scene(rng, 10, 30.0, Noise{});
  const std::span<const Iso3> bg(s.base_gripper);
  const std::span<const Iso3> ct(s.camera_target);

  const HandEyeResult two = hand_eye(bg.first(2), ct.first(2));
  EXPECT_FALSE(two.ok);
  EXPECT_NE(two.error.find("at least 3"), std::string::npos) << two.error;

  const HandEyeResult sizes = hand_eye(bg, ct.first(9));
  EXPECT_FALSE(sizes.ok);
  EXPECT_NE(sizes.error.find("10 robot poses but 9 tracker poses"), std::string::npos)
      << sizes.error;

  // Rotations about one axis only (with tracker-level noise): X's rotation about it is unseen.
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d axis = random_unit(rng);
  std::vector<Iso3> pa;
  std::vector<Iso3> pb;
  for (int i = 0; i < 10; ++i) {
    const Iso3 a = make_iso(exp_so3(axis * 30.0 * kDeg * u(rng)),
                            100.0 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const Iso3 b = (a * s.x).inverse() * s.y;
    pa.push_back(make_iso(a.linear() * exp_so3(gaussian3(rng, 0.05 * kDeg)), a.translation()));
    pb.push_back(make_iso(b.linear() * exp_so3(gaussian3(rng, 0.15 * kDeg)), b.translation()));
  }
  const HandEyeResult parallel = hand_eye(pa, pb);
  EXPECT_FALSE(parallel.ok);
  EXPECT_NE(parallel.error.find("rotation axes of the motions are all parallel"), std::string::npos)
      << parallel.error;
  EXPECT_NE(parallel.error.find("at least two different axes"), std::string::npos);
  std::printf("parallel axes: %s\n", parallel.error.c_str());

  // Pure translations: no motion rotates.
  std::vector<Iso3> ta;
  std::vector<Iso3> tb;
  for (int i = 0; i < 6; ++i) {
    const Iso3 a =
        make_iso(Eigen::Matrix3d::Identity(), 100.0 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    ta.push_back(a);
    tb.push_back((a * s.x).inverse() * s.y);
  }
  const HandEyeResult still = hand_eye(ta, tb);
  EXPECT_FALSE(still.ok);
  EXPECT_NE(still.error.find("barely rotates"), std::string::npos) << still.error;

  std::vector<Iso3> nan_bg(s.base_gripper);
  nan_bg[3].translation().x() = std::nan("");
  const HandEyeResult nan = hand_eye(nan_bg, ct);
  EXPECT_FALSE(nan.ok);
  EXPECT_NE(nan.error.find("pose 3 is not finite"), std::string::npos) << nan.error;
}

TEST(HandEye, MethodNames) {
  EXPECT_STREQ(hand_eye_method_name(HandEyeMethod::kTsaiLenz), "tsai-lenz");
  EXPECT_STREQ(hand_eye_method_name(HandEyeMethod::kParkMartin), "park-martin");
  EXPECT_STREQ(hand_eye_method_name(HandEyeMethod::kDaniilidis), "daniilidis");
  EXPECT_STREQ(hand_eye_method_name(HandEyeMethod::kRefined), "refined");
}

}  // namespace
