// Three-point mock-probe frame (host/src/calib/mock_probe.hpp): a known frame from its three
// touched points, measurement noise, and the degenerate point sets.
#include "calib/mock_probe.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace {

using sonoservo::host::calib::exp_so3;
using sonoservo::host::calib::Iso3;
using sonoservo::host::calib::make_iso;
using sonoservo::host::calib::rotation_distance;
using sonoservo::host::calib::three_point_frame;
using sonoservo::host::calib::ThreePointFrame;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(ThreePointFrame, RecoversAKnownFrame) {
  constexpr std::uint64_t kSeed = 0x3f0ULL;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  std::mt19937_64 rng(kSeed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(20.0, 80.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Iso3 truth = make_iso(exp_so3(Eigen::Vector3d(n(rng), n(rng), n(rng))),
                                100.0 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    const double lx = u(rng);
    const double ly = u(rng);
    // The +y point need not lie on the y axis: anywhere in the xy half-plane y > 0.
    const Eigen::Vector3d on_y_probe(20.0 * n(rng), ly, 0.0);
    const ThreePointFrame f = three_point_frame(
        truth.translation(), truth * Eigen::Vector3d(lx, 0.0, 0.0), truth * on_y_probe);
    ASSERT_TRUE(f.ok) << f.error;
    EXPECT_LT((f.frame_ref.linear() - truth.linear()).norm(), 1e-12);
    EXPECT_LT((f.frame_ref.translation() - truth.translation()).norm(), 1e-9);
    EXPECT_NEAR(f.frame_ref.linear().determinant(), 1.0, 1e-12);
    EXPECT_NEAR(f.x_length_mm, lx, 1e-9);
    EXPECT_NEAR(f.y_length_mm, on_y_probe.norm(), 1e-9);
    const double expected_ortho = std::abs(std::atan2(on_y_probe.x(), ly)) / kDeg;
    EXPECT_NEAR(f.orthogonality_error_deg, expected_ortho, 1e-7);
  }
}

TEST(ThreePointFrame, NoisyPointsGiveSmallAngularError) {
  constexpr std::uint64_t kSeed = 0x3f1ULL;
  std::printf("seed %llu\n", static_cast<unsigned long long>(kSeed));
  std::mt19937_64 rng(kSeed);
  // A calibrated pointer at 0.23 mm RMS per point, arms 50 mm long: the axis error is about
  // 0.23 / 50 rad = 0.26 deg per axis.
  std::normal_distribution<double> noise(0.0, 0.23 / std::sqrt(3.0));
  double sum2 = 0.0;
  constexpr int kTrials = 200;
  for (int trial = 0; trial < kTrials; ++trial) {
    const auto jitter = [&]() { return Eigen::Vector3d(noise(rng), noise(rng), noise(rng)); };
    const ThreePointFrame f = three_point_frame(jitter(), Eigen::Vector3d(50, 0, 0) + jitter(),
                                                Eigen::Vector3d(0, 50, 0) + jitter());
    ASSERT_TRUE(f.ok) << f.error;
    const double e = rotation_distance(f.frame_ref.linear(), Eigen::Matrix3d::Identity()) / kDeg;
    sum2 += e * e;
  }
  const double rms = std::sqrt(sum2 / kTrials);
  std::printf("three-point frame: rms rotation error %.3f deg over %d trials\n", rms, kTrials);
  EXPECT_GT(rms, 0.1);
  EXPECT_LT(rms, 0.8);
}

TEST(ThreePointFrame, DegeneratePointsAreRejected) {
  const Eigen::Vector3d o(10.0, 20.0, 30.0);
  const Eigen::Vector3d px = o + Eigen::Vector3d(40.0, 0.0, 0.0);
  const Eigen::Vector3d py = o + Eigen::Vector3d(0.0, 40.0, 0.0);

  const ThreePointFrame same_x = three_point_frame(o, o, py);
  EXPECT_FALSE(same_x.ok);
  EXPECT_NE(same_x.error.find("+x point lies 0.00 mm from the origin"), std::string::npos)
      << same_x.error;

  const ThreePointFrame same_y = three_point_frame(o, px, o + Eigen::Vector3d(0.1, 0.0, 0.0));
  EXPECT_FALSE(same_y.ok);
  EXPECT_NE(same_y.error.find("+y point lies"), std::string::npos) << same_y.error;

  const ThreePointFrame xy_same = three_point_frame(o, px, px);
  EXPECT_FALSE(xy_same.ok);
  EXPECT_NE(xy_same.error.find("coincide"), std::string::npos) << xy_same.error;

  const ThreePointFrame collinear = three_point_frame(o, px, o + Eigen::Vector3d(80.0, 2.0, 0.0));
  EXPECT_FALSE(collinear.ok);
  EXPECT_NE(collinear.error.find("nearly collinear"), std::string::npos) << collinear.error;

  const ThreePointFrame backwards = three_point_frame(o, px, o + Eigen::Vector3d(-80.0, 1.0, 0.0));
  EXPECT_FALSE(backwards.ok);
  EXPECT_NE(backwards.error.find("nearly collinear"), std::string::npos) << backwards.error;

  const ThreePointFrame nan = three_point_frame(o, Eigen::Vector3d(std::nan(""), 0.0, 0.0), py);
  EXPECT_FALSE(nan.ok);
  EXPECT_NE(nan.error.find("not finite"), std::string::npos) << nan.error;
}

}  // namespace
