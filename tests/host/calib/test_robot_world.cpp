// Robot-world AX = YB (host/src/calib/robot_world.hpp): the Shah closed form and its
// refinement against seeded ground truth, the marker-to-wrist use of seed 000, degenerate input.
#include "calib/robot_world.hpp"
#include "calib_test_support.hpp"

#include <gtest/gtest.h>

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
using sonoservo::host::calib::Iso3;
using sonoservo::host::calib::make_iso;
using sonoservo::host::calib::marker_to_wrist;
using sonoservo::host::calib::robot_world;
using sonoservo::host::calib::RobotWorldOptions;
using sonoservo::host::calib::RobotWorldResult;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Eigen::Matrix3d random_rotation(std::mt19937_64& rng, double max_deg) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> a(0.0, max_deg * kDeg);
  return exp_so3(Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() * a(rng));
}

/// Marker-to-wrist scene: T_robot_wrist[i] (encoders) and T_image_marker[i] (measured in the
/// 3D ultrasound volume) with T_robot_wrist X = Y T_image_marker.
struct Scene {
  Iso3 x;  // T_wrist_marker
  Iso3 y;  // T_robot_image
  std::vector<Iso3> robot_wrist;
  std::vector<Iso3> image_marker;
};

Scene make_scene(std::mt19937_64& rng, int poses, double max_deg, double noise_mm,
                 double noise_deg) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scene s;
  s.x = make_iso(random_rotation(rng, 180.0), Eigen::Vector3d(u(rng), u(rng), u(rng)) * 150.0);
  s.y = make_iso(random_rotation(rng, 180.0), Eigen::Vector3d(600.0, 100.0 * u(rng), 200.0));
  for (int i = 0; i < poses; ++i) {
    const Iso3 a =
        make_iso(random_rotation(rng, max_deg), Eigen::Vector3d(400.0, 0.0, 300.0) +
                                                    40.0 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    const Iso3 b = s.y.inverse() * a * s.x;
    s.robot_wrist.push_back(a);
    s.image_marker.push_back(make_iso(b.linear() * exp_so3(gaussian3(rng, noise_deg * kDeg)),
                                      b.translation() + gaussian3(rng, noise_mm)));
  }
  return s;
}

TEST(RobotWorld, NoiseFreeRecoversXAndY) {
  constexpr std::uint64_t kSeed = 0xa8ULL;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  std::mt19937_64 rng(kSeed);
  for (int trial = 0; trial < 5; ++trial) {
    const Scene s = make_scene(rng, 8, 30.0, 0.0, 0.0);
    for (const bool refine : {false, true}) {
      RobotWorldOptions opt;
      opt.refine = refine;
      const RobotWorldResult r = marker_to_wrist(s.robot_wrist, s.image_marker, opt);
      ASSERT_TRUE(r.ok) << r.error;
      EXPECT_LT(rot_err_deg(r.x, s.x), 1e-6);
      EXPECT_LT(trans_err_mm(r.x, s.x), 1e-5);
      EXPECT_LT(rot_err_deg(r.y, s.y), 1e-6);
      EXPECT_LT(trans_err_mm(r.y, s.y), 1e-5);
      EXPECT_LT(r.rotation_residual_deg, 1e-6);
      EXPECT_LT(r.translation_residual_mm, 1e-5);
      EXPECT_EQ(r.poses, 8U);
    }
  }
}

TEST(RobotWorld, UltrasoundNoiseHundredTrials) {
  // 3D ultrasound marker poses are far noisier than an optical tracker: 1 mm / 1 deg RMS.
  constexpr std::uint64_t kSeed = 0x000aULL;
  constexpr int kTrials = kAccuracyTrials;
  constexpr int kPoses = 15;
  constexpr double kMm = 1.0;
  constexpr double kRotDeg = 1.0;
  std::printf("seed %llu, %d trials, %d poses, B noise %.1f mm / %.1f deg RMS\n",
              static_cast<unsigned long long>(kSeed), kTrials, kPoses, kMm, kRotDeg);
  std::mt19937_64 rng(kSeed);
  double closed_r = 0.0, closed_t = 0.0, ref_r = 0.0, ref_t = 0.0, ref_yt = 0.0, res_t = 0.0;
  RobotWorldOptions closed;
  closed.refine = false;
  RobotWorldOptions refined;
  refined.rotation_sigma_deg = kRotDeg;
  refined.translation_sigma_mm = kMm;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Scene s = make_scene(rng, kPoses, 30.0, kMm, kRotDeg);
    const RobotWorldResult c = robot_world(s.robot_wrist, s.image_marker, closed);
    const RobotWorldResult r = robot_world(s.robot_wrist, s.image_marker, refined);
    ASSERT_TRUE(c.ok && r.ok) << c.error << r.error;
    closed_r += std::pow(rot_err_deg(c.x, s.x), 2);
    closed_t += std::pow(trans_err_mm(c.x, s.x), 2);
    ref_r += std::pow(rot_err_deg(r.x, s.x), 2);
    ref_t += std::pow(trans_err_mm(r.x, s.x), 2);
    ref_yt += std::pow(trans_err_mm(r.y, s.y), 2);
    res_t += std::pow(r.translation_residual_mm, 2);
  }
  const auto rms = [&](double s2) { return std::sqrt(s2 / kTrials); };
  std::printf("%-10s %12s %12s\n", "X error", "rms[deg]", "rms[mm]");
  std::printf("%-10s %12.4f %12.4f\n", "shah", rms(closed_r), rms(closed_t));
  std::printf("%-10s %12.4f %12.4f   (Y: %.4f mm; fit residual %.3f mm)\n", "refined", rms(ref_r),
              rms(ref_t), rms(ref_yt), rms(res_t));
  EXPECT_LE(rms(ref_r), 1.02 * rms(closed_r));
  EXPECT_LE(rms(ref_t), 1.02 * rms(closed_t));
  EXPECT_LT(rms(ref_r), 1.0);
  EXPECT_LT(rms(ref_t), 5.0);
  // The residual reflects the injected noise: about 1 mm per pose, less the fitted dof.
  EXPECT_GT(rms(res_t), 0.5);
  EXPECT_LT(rms(res_t), 1.5);
}

TEST(RobotWorld, DegenerateInputsAreRejected) {
  constexpr std::uint64_t kSeed = 0xbadULL;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  std::mt19937_64 rng(kSeed);
  const Scene s = make_scene(rng, 8, 30.0, 0.0, 0.0);
  const std::span<const Iso3> a(s.robot_wrist);
  const std::span<const Iso3> b(s.image_marker);

  const RobotWorldResult two = robot_world(a.first(2), b.first(2));
  EXPECT_FALSE(two.ok);
  EXPECT_NE(two.error.find("at least 3"), std::string::npos) << two.error;

  const RobotWorldResult sizes = marker_to_wrist(a, b.first(7));
  EXPECT_FALSE(sizes.ok);
  EXPECT_NE(sizes.error.find("marker-to-wrist: 8 A poses but 7 B poses"), std::string::npos)
      << sizes.error;

  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Iso3> pa;
  std::vector<Iso3> pb;
  for (int i = 0; i < 8; ++i) {
    const Iso3 wrist = make_iso(exp_so3(Eigen::Vector3d(0.0, 0.0, 40.0 * kDeg * u(rng))),
                                50.0 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    pa.push_back(wrist);
    pb.push_back(s.y.inverse() * wrist * s.x);
  }
  const RobotWorldResult parallel = robot_world(pa, pb);
  EXPECT_FALSE(parallel.ok);
  EXPECT_NE(parallel.error.find("all parallel"), std::string::npos) << parallel.error;
  std::printf("parallel axes: %s\n", parallel.error.c_str());

  std::vector<Iso3> ta(pa);
  for (Iso3& t : ta) t.linear().setIdentity();
  const RobotWorldResult still = robot_world(ta, pb);
  EXPECT_FALSE(still.ok);
  EXPECT_NE(still.error.find("barely rotates"), std::string::npos) << still.error;

  std::vector<Iso3> nan_b(s.image_marker);
  nan_b[5](0, 0) = std::nan("");
  const RobotWorldResult nan = robot_world(a, nan_b);
  EXPECT_FALSE(nan.ok);
  EXPECT_NE(nan.error.find("pose 5 is not finite"), std::string::npos) << nan.error;
}

}  // namespace
