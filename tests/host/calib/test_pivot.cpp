// Pivot calibration against ground truth, against the least-squares covariance theory over
// seeded trials, with outlier poses, and on the degenerate motions.
#include "calib/pivot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace sonoservo::host::calib {
namespace {

const Eigen::Vector3d kTip(3.0, -2.0, 160.0);         // stylus frame [mm]
const Eigen::Vector3d kPivot(120.0, -40.0, -1500.0);  // tracker frame [mm]

// Poses of a stylus pivoting about kPivot: the shaft tilted up to max_tilt_deg from a base
// orientation (about random axes perpendicular to it) and spun up to ±spin_deg about itself.
std::vector<Iso3> pivot_poses(std::mt19937_64& rng, std::size_t n, double max_tilt_deg,
                              double spin_deg) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double deg = 3.14159265358979323846 / 180.0;
  const Eigen::Matrix3d base = exp_so3(Eigen::Vector3d(0.4, -0.3, 0.2));
  std::vector<Iso3> poses;
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = 2.0 * 3.14159265358979323846 * u(rng);
    const double tilt = max_tilt_deg * deg * std::sqrt(u(rng));
    const double spin = spin_deg * deg * (2.0 * u(rng) - 1.0);
    const Eigen::Matrix3d r = base *
                              exp_so3(tilt * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0)) *
                              exp_so3(Eigen::Vector3d(0, 0, spin));
    poses.push_back(make_iso(r, kPivot - r * kTip));
  }
  return poses;
}

void add_position_noise(std::mt19937_64& rng, double sigma_axis, std::vector<Iso3>& poses) {
  std::normal_distribution<double> g(0.0, sigma_axis);
  for (auto& p : poses) p.translation() += Eigen::Vector3d(g(rng), g(rng), g(rng));
}

TEST(Pivot, RecoversTipAndPivotFromExactPoses) {
  const std::uint64_t seed = 7001;
  std::printf("[pivot] seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const auto poses = pivot_poses(rng, 50, 30.0, 45.0);
  const PivotResult r = calibrate_pivot(poses);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_LT((r.tip_stylus_mm - kTip).norm(), 1e-8);
  EXPECT_LT((r.pivot_tracker_mm - kPivot).norm(), 1e-8);
  EXPECT_LT(r.max_mm, 1e-8);
  EXPECT_GT(r.rotation_spread_deg, 40.0);
  ASSERT_EQ(r.weights.size(), poses.size());
  for (const double w : r.weights) EXPECT_GT(w, 0.99);
}

// Noise: isotropic Gaussian on the tracked marker position (the pose translation), 0.23 mm
// RMS in 3-D (sigma = 0.23/sqrt(3) per axis); no rotation noise. Theory: the tip block of
// sigma² (AᵀA)⁻¹ from the noise-free design matrix; checked for the plain least squares and
// for the default robust (IRLS) solution, which loses a little efficiency.
TEST(Pivot, TipErrorMatchesLeastSquaresTheory) {
  const std::uint64_t seed = 7002;
  const int trials = 400;
  const double sigma = 0.23 / std::sqrt(3.0);
  std::mt19937_64 rng(seed);
  const auto clean = pivot_poses(rng, 100, 25.0, 30.0);
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  for (const auto& p : clean) {
    Eigen::Matrix<double, 3, 6> a;
    a << p.linear(), -Eigen::Matrix3d::Identity();
    ata += a.transpose() * a;
  }
  const Eigen::Matrix<double, 6, 6> cov = sigma * sigma * ata.inverse();
  const double tip_theory = std::sqrt(cov.topLeftCorner<3, 3>().trace());
  const double pivot_theory = std::sqrt(cov.bottomRightCorner<3, 3>().trace());
  PivotOptions plain_opt;
  plain_opt.irls_iterations = 0;
  double lsq2 = 0.0;
  double tip2 = 0.0;
  double pivot2 = 0.0;
  double reported = 0.0;
  double rms2 = 0.0;
  for (int t = 0; t < trials; ++t) {
    auto poses = clean;
    add_position_noise(rng, sigma, poses);
    const PivotResult plain = calibrate_pivot(poses, plain_opt);
    const PivotResult r = calibrate_pivot(poses);
    ASSERT_TRUE(plain.ok) << plain.error;
    ASSERT_TRUE(r.ok) << r.error;
    lsq2 += (plain.tip_stylus_mm - kTip).squaredNorm();
    tip2 += (r.tip_stylus_mm - kTip).squaredNorm();
    pivot2 += (r.pivot_tracker_mm - kPivot).squaredNorm();
    reported += r.tip_covariance_mm2.trace();
    rms2 += r.rms_mm * r.rms_mm;
  }
  const double lsq = std::sqrt(lsq2 / trials);
  const double tip = std::sqrt(tip2 / trials);
  const double pivot = std::sqrt(pivot2 / trials);
  const double rep = std::sqrt(reported / trials);
  const double rms = std::sqrt(rms2 / trials);
  const double rms_theory = 0.23 * std::sqrt(1.0 - 6.0 / 300.0);  // (3n - 6) / 3n of FLE²
  std::printf("[pivot] seed %llu, %d trials, 100 poses, 25 deg tilt, noise 0.23 mm RMS (3D)\n",
              static_cast<unsigned long long>(seed), trials);
  std::printf("  %-28s %10s %10s %7s\n", "quantity", "measured", "theory", "ratio");
  std::printf("  %-28s %10.4f %10.4f %7.3f\n", "RMS tip error, LSQ [mm]", lsq, tip_theory,
              lsq / tip_theory);
  std::printf("  %-28s %10.4f %10.4f %7.3f\n", "RMS tip error, IRLS [mm]", tip, tip_theory,
              tip / tip_theory);
  std::printf("  %-28s %10.4f %10.4f %7.3f\n", "RMS pivot error, IRLS [mm]", pivot, pivot_theory,
              pivot / pivot_theory);
  std::printf("  %-28s %10.4f %10.4f %7.3f\n", "reported tip sd [mm]", rep, tip_theory,
              rep / tip_theory);
  std::printf("  %-28s %10.4f %10.4f %7.3f\n", "RMS residual [mm]", rms, rms_theory,
              rms / rms_theory);
  EXPECT_LT(std::abs(lsq / tip_theory - 1.0), 0.10);
  EXPECT_LT(std::abs(tip / tip_theory - 1.0), 0.10);
  EXPECT_LT(std::abs(pivot / pivot_theory - 1.0), 0.10);
  EXPECT_LT(std::abs(rep / tip_theory - 1.0), 0.10);
  EXPECT_LT(std::abs(rms / rms_theory - 1.0), 0.10);
}

TEST(Pivot, ReweightingRejectsOutlierPoses) {
  const std::uint64_t seed = 7003;
  std::printf("[pivot] outlier seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  auto poses = pivot_poses(rng, 100, 25.0, 30.0);
  add_position_noise(rng, 0.23 / std::sqrt(3.0), poses);
  // Five poses where the tip slipped out of the divot by 4 to 8 mm.
  const std::vector<std::size_t> bad = {7, 23, 51, 66, 90};
  for (std::size_t k = 0; k < bad.size(); ++k) {
    const Eigen::Vector3d dir =
        Eigen::Vector3d(0.6, 0.8, 0.3 * static_cast<double>(k)).normalized();
    poses[bad[k]].translation() += (4.0 + static_cast<double>(k)) * dir;
  }
  PivotOptions plain_opt;
  plain_opt.irls_iterations = 0;
  const PivotResult plain = calibrate_pivot(poses, plain_opt);
  const PivotResult r = calibrate_pivot(poses);
  ASSERT_TRUE(plain.ok) << plain.error;
  ASSERT_TRUE(r.ok) << r.error;
  // Error of the calibration: tip and pivot together (a slipped tip biases both).
  const auto error = [](const PivotResult& x) {
    return std::hypot((x.tip_stylus_mm - kTip).norm(), (x.pivot_tracker_mm - kPivot).norm());
  };
  const double plain_err = error(plain);
  const double err = error(r);
  std::printf("  tip+pivot error: plain LSQ %.3f mm, IRLS %.3f mm; IRLS rms %.3f mm\n", plain_err,
              err, r.rms_mm);
  for (const std::size_t i : bad) EXPECT_EQ(r.weights[i], 0.0) << i;
  std::size_t kept = 0;
  for (const double w : r.weights) kept += w > 0.0 ? 1 : 0;
  EXPECT_EQ(kept, poses.size() - bad.size());
  EXPECT_LT(err, 0.2);
  EXPECT_LT(err, 0.5 * plain_err);
  EXPECT_LT(r.rms_mm, 0.4);
  EXPECT_GT(r.residuals_mm[bad[0]], 3.0);
}

TEST(Pivot, DegenerateMotionsFailWithAMessage) {
  const std::uint64_t seed = 7004;
  std::printf("[pivot] seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  auto poses = pivot_poses(rng, 3, 25.0, 30.0);
  PivotResult r = calibrate_pivot(poses);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("at least 4"), std::string::npos) << r.error;

  // Static: the stylus barely moves (0.5 deg) - only noise.
  poses = pivot_poses(rng, 100, 0.5, 0.0);
  add_position_noise(rng, 0.1, poses);
  r = calibrate_pivot(poses);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("barely rotates"), std::string::npos) << r.error;
  EXPECT_LT(r.rotation_spread_deg, 1.1);

  // Rotation about one axis only (the shaft spun about itself through the pivot): the tip
  // is free along the shaft.
  poses = pivot_poses(rng, 100, 0.0, 90.0);
  r = calibrate_pivot(poses);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("single axis"), std::string::npos) << r.error;
  EXPECT_GT(r.rotation_spread_deg, 90.0);

  // Single axis perpendicular to the shaft (a hinge): also undetermined along that axis.
  poses.clear();
  for (int i = 0; i < 60; ++i) {
    const Eigen::Matrix3d rot = exp_so3(Eigen::Vector3d(0.01 * i, 0, 0));
    poses.push_back(make_iso(rot, kPivot - rot * kTip));
  }
  r = calibrate_pivot(poses);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("single axis"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("(1.00, 0.00, 0.00)"), std::string::npos) << r.error;

  poses = pivot_poses(rng, 20, 25.0, 30.0);
  poses[5].translation().x() = std::nan("");
  r = calibrate_pivot(poses);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("non-finite"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace sonoservo::host::calib
