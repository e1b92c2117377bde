// Paired-point registration against ground truth and against the Fitzpatrick–West–Maurer
// predictions (FRE, TRE, leave-one-out), outlier rejection, and the degenerate inputs.
#include "calib/registration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace sonoservo::host::calib {
namespace {

// Seven fiducials spread over a ~100 mm volume (a typical phantom / patient layout).
std::vector<Eigen::Vector3d> fiducials() {
  return {{0, 0, 0},    {100, 0, 10}, {0, 90, -5}, {95, 85, 20},
          {50, 40, 60}, {20, 70, 35}, {80, 20, 45}};
}

Iso3 random_pose(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Vector3d w(g(rng), g(rng), g(rng));
  const Eigen::Vector3d t(100 * g(rng), 100 * g(rng), 100 * g(rng));
  return make_iso(exp_so3(w), t);
}

double transform_error_mm(const Iso3& a, const Iso3& b, const Eigen::Vector3d& at) {
  return (a * at - b * at).norm();
}

TEST(Registration, RecoversAnExactTransform) {
  const std::uint64_t seed = 20261213;
  std::printf("[registration] seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const auto moving = fiducials();
  for (int trial = 0; trial < 20; ++trial) {
    const Iso3 truth = random_pose(rng);
    std::vector<Eigen::Vector3d> fixed;
    fixed.reserve(moving.size());
    for (const auto& p : moving) fixed.push_back(truth * p);
    const RegistrationResult r = register_points(moving, fixed);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_LT(transform_error_mm(r.fixed_moving, truth, {50, 50, 50}), 1e-9);
    EXPECT_LT(r.fre_max_mm, 1e-9);
    EXPECT_NEAR(r.fixed_moving.linear().determinant(), 1.0, 1e-12);
    EXPECT_EQ(r.inliers, moving.size());
    ASSERT_EQ(r.residuals_mm.size(), moving.size());
    for (const double loo : r.loo_tre_mm) EXPECT_LT(loo, 1e-9);
  }
}

TEST(Registration, NeverReturnsAReflection) {
  // fixed is the mirror image of moving: the unguarded SVD solution is a reflection.
  const auto moving = fiducials();
  std::vector<Eigen::Vector3d> fixed;
  fixed.reserve(moving.size());
  for (const auto& p : moving) fixed.emplace_back(p.x(), p.y(), -p.z());
  const RegistrationResult r = register_points(moving, fixed);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_NEAR(r.fixed_moving.linear().determinant(), 1.0, 1e-12);
  EXPECT_NEAR(
      (r.fixed_moving.linear().transpose() * r.fixed_moving.linear() - Eigen::Matrix3d::Identity())
          .norm(),
      0.0, 1e-12);
  EXPECT_GT(r.fre_rms_mm, 1.0);  // a mirror cannot be matched by a rotation
}

// FLE convention: 0.23 mm is the RMS of the 3D localisation error, so each axis gets
// sigma = 0.23 / sqrt(3); the noise is on the fixed (tracker) points only.
TEST(Registration, FreAndTreMatchFitzpatrickWestMaurer) {
  const std::uint64_t seed = 6001;
  const int trials = 600;
  const double fle = 0.23;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, fle / std::sqrt(3.0));
  const auto moving = fiducials();
  const Eigen::Vector3d target(60, 40, 150);  // ~120 mm from the centroid, outside the hull
  double fre2 = 0.0;
  double tre2 = 0.0;
  double loo2 = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    const Iso3 truth = random_pose(rng);
    std::vector<Eigen::Vector3d> fixed;
    fixed.reserve(moving.size());
    for (const auto& p : moving) {
      fixed.push_back(truth * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
    const RegistrationResult r = register_points(moving, fixed);
    ASSERT_TRUE(r.ok) << r.error;
    fre2 += r.fre_rms_mm * r.fre_rms_mm;
    tre2 += (r.fixed_moving * target - truth * target).squaredNorm();
    for (const double l : r.loo_tre_mm) loo2 += l * l;
  }
  const double fre = std::sqrt(fre2 / trials);
  const double tre = std::sqrt(tre2 / trials);
  const double loo = std::sqrt(loo2 / (trials * static_cast<double>(moving.size())));
  const double fre_theory = expected_fre_rms(moving.size(), fle);
  const double tre_theory = predicted_tre_rms(moving, fle, target);
  // Leave-one-out: the N-1 registration's TRE at the left-out fiducial plus that fiducial's
  // own FLE (independent of the N-1 others): <LOO²> = TRE²_{N-1}(x_i) + FLE².
  double loo_theory2 = 0.0;
  for (std::size_t i = 0; i < moving.size(); ++i) {
    std::vector<Eigen::Vector3d> others;
    for (std::size_t j = 0; j < moving.size(); ++j) {
      if (j != i) others.push_back(moving[j]);
    }
    const double t = predicted_tre_rms(others, fle, moving[i]);
    loo_theory2 += t * t + fle * fle;
  }
  const double loo_theory = std::sqrt(loo_theory2 / static_cast<double>(moving.size()));
  std::printf("[registration] seed %llu, %d trials, N = %zu, FLE %.3f mm RMS (3D)\n",
              static_cast<unsigned long long>(seed), trials, moving.size(), fle);
  std::printf("  %-22s %10s %10s %7s\n", "quantity", "measured", "theory", "ratio");
  std::printf("  %-22s %10.4f %10.4f %7.3f\n", "RMS FRE [mm]", fre, fre_theory, fre / fre_theory);
  std::printf("  %-22s %10.4f %10.4f %7.3f\n", "RMS TRE @target [mm]", tre, tre_theory,
              tre / tre_theory);
  std::printf("  %-22s %10.4f %10.4f %7.3f\n", "RMS LOO TRE [mm]", loo, loo_theory,
              loo / loo_theory);
  EXPECT_LT(std::abs(fre / fre_theory - 1.0), 0.10);
  EXPECT_LT(std::abs(tre / tre_theory - 1.0), 0.10);
  EXPECT_LT(std::abs(loo / loo_theory - 1.0), 0.10);
}

TEST(Registration, TreTheoryAtTheCentroidIsFleOverRootN) {
  const auto f = fiducials();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : f) c += p;
  c /= static_cast<double>(f.size());
  EXPECT_NEAR(predicted_tre_rms(f, 0.3, c), 0.3 / std::sqrt(7.0), 1e-12);
  EXPECT_GT(predicted_tre_rms(f, 0.3, c + Eigen::Vector3d(0, 0, 200)), 0.3);
  EXPECT_TRUE(std::isnan(expected_fre_rms(2, 0.3)));
  EXPECT_NEAR(expected_fre_rms(4, 0.3), 0.3 * std::sqrt(0.5), 1e-12);
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  EXPECT_TRUE(std::isnan(predicted_tre_rms(line, 0.3, c)));
}

TEST(Registration, RejectsADisplacedFiducial) {
  const std::uint64_t seed = 6002;
  std::printf("[registration] outlier seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.23 / std::sqrt(3.0));
  auto moving = fiducials();
  moving.emplace_back(10, 40, 20);  // 8 fiducials
  const Eigen::Vector3d target(60, 40, 150);
  for (std::size_t bad = 0; bad < moving.size(); ++bad) {
    const Iso3 truth = random_pose(rng);
    std::vector<Eigen::Vector3d> fixed;
    fixed.reserve(moving.size());
    for (const auto& p : moving) {
      fixed.push_back(truth * p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    fixed[bad] += 10.0 * dir;

    const RegistrationResult plain = register_points(moving, fixed);
    ASSERT_TRUE(plain.ok) << plain.error;
    EXPECT_EQ(plain.inliers, moving.size());
    const double plain_tre = (plain.fixed_moving * target - truth * target).norm();

    RegistrationOptions opt;
    opt.outlier_threshold_mm = 1.5;
    const RegistrationResult r = register_points(moving, fixed, opt);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.inliers, moving.size() - 1);
    for (std::size_t i = 0; i < moving.size(); ++i) EXPECT_EQ(r.inlier[i], i != bad) << i;
    EXPECT_GT(r.residuals_mm[bad], 8.0);
    EXPECT_GT(r.loo_tre_mm[bad], 8.0);
    EXPECT_LT(r.fre_max_mm, 1.0);
    const double tre = (r.fixed_moving * target - truth * target).norm();
    EXPECT_LT(tre, 1.0);
    EXPECT_LT(tre, plain_tre);
    EXPECT_LT(rotation_distance(r.fixed_moving.linear(), truth.linear()), 0.01);
  }
}

TEST(Registration, StopsRejectingAtMinPoints) {
  // Large noise on every point and a tiny threshold: rejection must stop at min_points.
  const auto moving = fiducials();
  const std::uint64_t seed = 6003;
  std::printf("[registration] seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 2.0);
  std::vector<Eigen::Vector3d> fixed;
  fixed.reserve(moving.size());
  for (const auto& p : moving) fixed.push_back(p + Eigen::Vector3d(noise(rng), noise(rng), 0));
  RegistrationOptions opt;
  opt.outlier_threshold_mm = 1e-6;
  opt.min_points = 5;
  const RegistrationResult r = register_points(moving, fixed, opt);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.inliers, 5u);
  // With 5 inliers, every leave-one-out still has 4 points: all finite.
  for (const double l : r.loo_tre_mm) EXPECT_TRUE(std::isfinite(l));
}

TEST(Registration, DegenerateInputsFailWithAMessage) {
  const auto good = fiducials();
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  RegistrationResult r = register_points(two, two);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("at least 3"), std::string::npos) << r.error;

  const std::vector<Eigen::Vector3d> six(good.begin(), good.end() - 1);
  r = register_points(good, six);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("paired"), std::string::npos) << r.error;

  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {10, 10, 0}, {20, 20, 0}, {35, 35, 0}};
  r = register_points(line, line);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("points are collinear"), std::string::npos) << r.error;
  // Nearly collinear (2 µm off the line over 35 mm) is still refused.
  std::vector<Eigen::Vector3d> almost = line;
  almost[1].z() = 0.002;
  r = register_points(almost, line);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("collinear"), std::string::npos) << r.error;

  const std::vector<Eigen::Vector3d> same(4, Eigen::Vector3d(5, 5, 5));
  r = register_points(same, same);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("coincide"), std::string::npos) << r.error;

  // The fixed set is checked too.
  r = register_points(std::vector<Eigen::Vector3d>(good.begin(), good.begin() + 4), line);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("fixed points are collinear"), std::string::npos) << r.error;

  std::vector<Eigen::Vector3d> bad = good;
  bad[3].y() = std::nan("");
  r = register_points(good, bad);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("non-finite"), std::string::npos) << r.error;

  RegistrationOptions opt;
  opt.min_points = 8;
  r = register_points(good, good, opt);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("at least 8"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace sonoservo::host::calib
