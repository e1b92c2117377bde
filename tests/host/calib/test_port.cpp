// Port (fulcrum) estimation: ground truth with noisy shaft lines (seeded), against the
// least-squares covariance over trials, the online estimator against the batch one (with and
// without forgetting), and the degenerate inputs.
#include "calib/port.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "calib/rigid.hpp"

namespace sonoservo::host::calib {
namespace {

const Eigen::Vector3d kPort(30.0, -20.0, 80.0);

// Shaft lines through port, tilted up to max_tilt_deg from a mean axis; the line's point is
// the tracked tool-frame origin 20–120 mm out along the shaft, plus isotropic Gaussian noise
// (sigma_axis per axis).
std::vector<Line3> shaft_lines(std::mt19937_64& rng, std::size_t n, double max_tilt_deg,
                               double sigma_axis, const Eigen::Vector3d& port = kPort) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, sigma_axis);
  const Eigen::Matrix3d base = exp_so3(Eigen::Vector3d(0.3, 0.5, -0.2));
  std::vector<Line3> lines;
  for (std::size_t i = 0; i < n; ++i) {
    const double phi = 2.0 * 3.14159265358979323846 * u(rng);
    const double tilt = max_tilt_deg * 3.14159265358979323846 / 180.0 * std::sqrt(u(rng));
    const Eigen::Vector3d d = base *
                              exp_so3(tilt * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0)) *
                              Eigen::Vector3d::UnitZ();
    Line3 l;
    l.direction = d;
    l.point_mm = port + (20.0 + 100.0 * u(rng)) * d + Eigen::Vector3d(g(rng), g(rng), g(rng));
    lines.push_back(l);
  }
  return lines;
}

TEST(Port, FindsTheExactPort) {
  const std::uint64_t seed = 8001;
  std::printf("[port] seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const auto lines = shaft_lines(rng, 10, 20.0, 0.0);
  const PortResult r = estimate_port(lines);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_LT((r.port_mm - kPort).norm(), 1e-9);
  EXPECT_LT(r.max_distance_mm, 1e-9);
  EXPECT_EQ(r.distances_mm.size(), lines.size());
}

// Noise: isotropic Gaussian on each line's point, 0.23 mm RMS in 3-D (sigma 0.23/sqrt(3) per
// axis; only the two components across the line matter). Theory: sigma² (Σ P_i)⁻¹.
TEST(Port, ErrorMatchesLeastSquaresTheory) {
  const std::uint64_t seed = 8002;
  const int trials = 1000;
  const double sigma = 0.23 / std::sqrt(3.0);
  std::mt19937_64 rng(seed);
  double err2 = 0.0;
  double theory2 = 0.0;
  double reported2 = 0.0;
  double within = 0.0;
  for (int t = 0; t < trials; ++t) {
    const auto lines = shaft_lines(rng, 40, 25.0, sigma);
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    for (const auto& l : lines)
      normal += Eigen::Matrix3d::Identity() - l.direction * l.direction.transpose();
    const Eigen::Matrix3d cov = sigma * sigma * normal.inverse();
    const PortResult r = estimate_port(lines);
    ASSERT_TRUE(r.ok) << r.error;
    const Eigen::Vector3d e = r.port_mm - kPort;
    err2 += e.squaredNorm();
    theory2 += cov.trace();
    reported2 += r.covariance_mm2.trace();
    // Mahalanobis distance with the reported covariance: chi² with 3 dof, 99 % below 11.34.
    within += e.dot(r.covariance_mm2.inverse() * e) < 11.34 ? 1.0 : 0.0;
  }
  const double err = std::sqrt(err2 / trials);
  const double theory = std::sqrt(theory2 / trials);
  const double reported = std::sqrt(reported2 / trials);
  std::printf("[port] seed %llu, %d trials, 40 lines, 25 deg tilt, noise 0.23 mm RMS (3D)\n",
              static_cast<unsigned long long>(seed), trials);
  std::printf("  %-26s %10s %10s %7s\n", "quantity", "measured", "theory", "ratio");
  std::printf("  %-26s %10.4f %10.4f %7.3f\n", "RMS port error [mm]", err, theory, err / theory);
  std::printf("  %-26s %10.4f %10.4f %7.3f\n", "reported sd [mm]", reported, theory,
              reported / theory);
  std::printf("  inside the 99 %% ellipsoid: %.1f %%\n", 100.0 * within / trials);
  EXPECT_LT(std::abs(err / theory - 1.0), 0.10);
  EXPECT_LT(std::abs(reported / theory - 1.0), 0.10);
  EXPECT_GT(within / trials, 0.96);
}

TEST(Port, OnlineEstimatorEqualsBatch) {
  const std::uint64_t seed = 8003;
  std::printf("[port] seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const auto lines = shaft_lines(rng, 60, 20.0, 0.2);
  const PortResult batch = estimate_port(lines);
  PortEstimator online;
  for (const auto& l : lines) online.add(l);
  const PortResult r = online.estimate();
  ASSERT_TRUE(batch.ok) << batch.error;
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_LT((r.port_mm - batch.port_mm).norm(), 1e-9);
  EXPECT_NEAR(r.rms_distance_mm, batch.rms_distance_mm, 1e-9);
  EXPECT_LT((r.covariance_mm2 - batch.covariance_mm2).norm(), 1e-12);
  EXPECT_TRUE(std::isnan(r.max_distance_mm));
  EXPECT_TRUE(r.distances_mm.empty());
  EXPECT_EQ(online.count(), lines.size());

  // forget(0.5) between two halves = the first half added with weight 0.5.
  PortEstimator forgetting;
  PortEstimator weighted;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i == 30) forgetting.forget(0.5);
    forgetting.add(lines[i]);
    weighted.add(lines[i], i < 30 ? 0.5 : 1.0);
  }
  const PortResult f = forgetting.estimate();
  const PortResult w = weighted.estimate();
  ASSERT_TRUE(f.ok) << f.error;
  EXPECT_LT((f.port_mm - w.port_mm).norm(), 1e-9);
  EXPECT_LT((f.covariance_mm2 - w.covariance_mm2).norm(), 1e-12);
  EXPECT_NEAR(forgetting.total_weight(), 45.0, 1e-12);

  online.reset();
  EXPECT_EQ(online.count(), 0u);
  EXPECT_FALSE(online.estimate().ok);
}

TEST(Port, ForgettingFollowsAMovingPort) {
  // The patient moves: the port shifts by 5 mm half-way; with 0.95 forgetting per line the
  // estimate follows, without it it stays in between.
  const std::uint64_t seed = 8004;
  std::printf("[port] seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const Eigen::Vector3d moved = kPort + Eigen::Vector3d(5, 0, 0);
  const auto before = shaft_lines(rng, 200, 15.0, 0.1);
  const auto after = shaft_lines(rng, 200, 15.0, 0.1, moved);
  PortEstimator fast;
  PortEstimator all;
  for (const auto* set : {&before, &after}) {
    for (const auto& l : *set) {
      fast.forget(0.95);
      fast.add(l);
      all.add(l);
    }
  }
  const PortResult f = fast.estimate();
  const PortResult a = all.estimate();
  ASSERT_TRUE(f.ok) << f.error;
  ASSERT_TRUE(a.ok) << a.error;
  std::printf("[port] moving port: forgetting error %.3f mm, no forgetting %.3f mm\n",
              (f.port_mm - moved).norm(), (a.port_mm - moved).norm());
  EXPECT_LT((f.port_mm - moved).norm(), 0.3);
  EXPECT_GT((a.port_mm - moved).norm(), 1.5);
}

TEST(Port, DegenerateInputsFailWithAMessage) {
  const std::uint64_t seed = 8005;
  std::printf("[port] seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  auto lines = shaft_lines(rng, 1, 20.0, 0.0);
  PortResult r = estimate_port(lines);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("at least 2"), std::string::npos) << r.error;

  // All parallel (the shaft translated, not pivoted), and nearly so (0.3 deg).
  for (const double tilt : {0.0, 0.3}) {
    lines = shaft_lines(rng, 50, tilt, 0.0);
    for (auto& l : lines) l.point_mm += Eigen::Vector3d(rng() % 7, rng() % 5, 0.0);
    r = estimate_port(lines);
    EXPECT_FALSE(r.ok) << tilt;
    EXPECT_NE(r.error.find("parallel"), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("must pivot through the port"), std::string::npos) << r.error;
  }

  lines = shaft_lines(rng, 5, 20.0, 0.0);
  lines[2].direction.setZero();
  r = estimate_port(lines);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("line 2"), std::string::npos) << r.error;

  PortEstimator est;
  est.add(lines[0]);
  est.add(lines[2]);                // zero direction: skipped
  est.add(lines[1], std::nan(""));  // bad weight: skipped
  est.add(lines[3], -1.0);
  EXPECT_EQ(est.rejected(), 3u);
  EXPECT_EQ(est.count(), 1u);
  EXPECT_FALSE(est.estimate().ok);
  est.add(lines[4]);
  EXPECT_TRUE(est.estimate().ok) << est.estimate().error;
  est.forget(0.0);
  EXPECT_FALSE(est.estimate().ok);
}

}  // namespace
}  // namespace sonoservo::host::calib
