// Chain error budget (calib/error_budget.hpp): first-order propagation against closed forms and
// against Monte Carlo, and report 001's T_GOAL chain (§3.7, §3.9) against its 23.11 mm sum.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <vector>

#include "calib/error_budget.hpp"
#include "calib/rigid.hpp"

namespace {

using namespace sonoservo::host::calib;
using Mat6 = Eigen::Matrix<double, 6, 6>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

double sum(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0);
}

Iso3 random_pose(std::mt19937_64& rng, double trans_mm) {
  std::normal_distribution<double> n(0.0, 1.0);
  return make_iso(exp_so3(Eigen::Vector3d(n(rng), n(rng), n(rng))),
                  trans_mm * Eigen::Vector3d(n(rng), n(rng), n(rng)));
}

TEST(ErrorBudget, SingleLinkMatchesClosedForm) {
  const std::uint64_t seed = 601;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const Iso3 t = random_pose(rng, 100.0);
  const Eigen::Vector3d p(120.0, -40.0, 250.0);
  // A general (correlated) covariance: C = L L^T.
  std::normal_distribution<double> n(0.0, 1.0);
  Mat6 l = Mat6::Zero();
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j <= i; ++j) l(i, j) = n(rng);
  }
  l.topRows<3>() *= 0.01;  // rad
  const Mat6 c = l * l.transpose();
  const std::vector<ChainLink> chain = {ChainLink{"one", t, c}};
  const BudgetResult r = propagate(chain, p);
  ASSERT_TRUE(r.ok) << r.error;
  // d p = w x (R p) + rho = -[R p]x w + rho.
  Eigen::Matrix<double, 3, 6> j;
  j << -skew(t.linear() * p), Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d expected = j * c * j.transpose();
  EXPECT_LT((r.covariance_mm2 - expected).norm(), 1e-9 * expected.norm());
  EXPECT_LT((r.point_out - t * p).norm(), 1e-12);
  EXPECT_NEAR(r.contribution_mm2[0], expected.trace(), 1e-9);

  // Isotropic: trace = trans^2 + (2/3) rot^2 |R p|^2.
  const ChainLink iso = isotropic_link("iso", t, 0.5, 2.0);
  const BudgetResult ri = propagate(std::span(&iso, 1), p);
  ASSERT_TRUE(ri.ok);
  const double rot = 0.5 * kDeg;
  const double want = 4.0 + 2.0 / 3.0 * rot * rot * p.squaredNorm();
  EXPECT_NEAR(ri.rms_mm, std::sqrt(want), 1e-9);
  EXPECT_NEAR(ri.naive_sum_rms_mm, 2.0, 1e-12);
}

// A calibration with a small rotation error far from the point outweighs a larger
// translation error elsewhere, and the translation-only sum the report used misses it.
TEST(ErrorBudget, LeverArmMakesRotationDominate) {
  const Iso3 far = make_iso(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0));
  const std::vector<ChainLink> chain = {
      isotropic_link("tracker", make_iso(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 500)),
                     0.0, 1.0),
      isotropic_link("calibration", far, 0.5, 0.5)};
  const Eigen::Vector3d p(0.0, 0.0, 500.0);  // 500 mm from the calibration link's origin
  const BudgetResult r = propagate(chain, p);
  ASSERT_TRUE(r.ok) << r.error;
  const double lever = 0.5 * kDeg * 500.0 * std::sqrt(2.0 / 3.0);
  std::printf(
      "tracker %.3f mm, calibration %.3f mm (rotation lever alone %.3f mm); total %.3f "
      "mm, naive sum %.3f mm\n",
      r.contribution_rms_mm[0], r.contribution_rms_mm[1], lever, r.rms_mm, r.naive_sum_rms_mm);
  EXPECT_GT(r.contribution_rms_mm[1], 3.0 * r.contribution_rms_mm[0]);
  EXPECT_NEAR(r.contribution_mm2[1], lever * lever + 0.25, 1e-9);
  EXPECT_GT(r.rms_mm, r.naive_sum_rms_mm);  // the naive sum is no bound
}

void print_table(const std::vector<ChainLink>& chain, const BudgetResult& fo,
                 const BudgetResult& mc) {
  std::printf("%-28s %9s %9s %12s %12s %7s\n", "link", "trans[mm]", "rot[deg]", "1st-order",
              "MonteCarlo", "share");
  for (std::size_t k = 0; k < chain.size(); ++k) {
    const Mat6& c = chain[k].covariance;
    std::printf("%-28s %9.3f %9.3f %9.3f mm %9.3f mm %6.1f%%\n", chain[k].name.c_str(),
                std::sqrt(c.block<3, 3>(3, 3).trace()),
                std::sqrt(c.block<3, 3>(0, 0).trace()) / kDeg, fo.contribution_rms_mm[k],
                mc.contribution_rms_mm[k], 100.0 * fo.contribution_mm2[k] / fo.rms_mm / fo.rms_mm);
  }
  std::printf("%-28s %9.3f %9s %9.3f mm %9.3f mm (ratio MC/1st %.3f)\n", "total (naive sum)",
              fo.naive_sum_rms_mm, "", fo.rms_mm, mc.rms_mm, mc.rms_mm / fo.rms_mm);
}

TEST(ErrorBudget, FirstOrderAgreesWithMonteCarlo) {
  const std::uint64_t seed = 8086;
  std::printf("seed %llu, 10000 samples\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  std::vector<ChainLink> chain;
  chain.reserve(4);
  for (int k = 0; k < 4; ++k) {
    chain.push_back(isotropic_link("link " + std::to_string(k), random_pose(rng, 150.0),
                                   0.2 + 0.2 * k, 0.3 + 0.5 * k));
  }
  chain[2].covariance(3, 4) = chain[2].covariance(4, 3) = 0.1;  // a correlated one
  const Eigen::Vector3d p(30.0, 60.0, 90.0);
  const BudgetResult fo = propagate(chain, p);
  const BudgetResult mc = monte_carlo(chain, p, 10000, seed);
  ASSERT_TRUE(fo.ok) << fo.error;
  ASSERT_TRUE(mc.ok) << mc.error;
  print_table(chain, fo, mc);
  EXPECT_NEAR(mc.rms_mm / fo.rms_mm, 1.0, 0.03);
  for (std::size_t k = 0; k < chain.size(); ++k) {
    EXPECT_NEAR(mc.contribution_mm2[k] / fo.contribution_mm2[k], 1.0, 0.08) << k;
  }
  EXPECT_LT((mc.covariance_mm2 - fo.covariance_mm2).norm(), 0.08 * fo.covariance_mm2.norm());
  EXPECT_NEAR(sum(fo.contribution_mm2), fo.covariance_mm2.trace(), 1e-9);
  EXPECT_NEAR(sum(mc.contribution_mm2) / mc.covariance_mm2.trace(), 1.0, 0.05);
  EXPECT_LT((mc.point_out - fo.point_out).norm(), 1e-9);
  EXPECT_LT(mc.mean_offset_mm.norm(), 0.1 * fo.rms_mm);
}

// Report 001 §3.7: T_GOAL = T_BE T_ET T_MARKER T_MF T_FR T_EG^-1, the goal robot probe tip in
// the robot base. Nominals: T_ET and T_MF from the report's matrices (§3.6.3, §3.5.3, rotations
// orthonormalised); the others plausible stand-ins (the report gives none). Link accuracies:
// - T_BE robot: 0.5 mm, 0.05 deg — ASSUMED (the report gives no Robodoc figure);
// - T_ET hand-eye: 6.70 mm = |[2.8921 4.7664 -3.7125]| (§3.6.3), 0.3 deg assumed;
// - T_MARKER MicronTracker: 0.23 mm RMS (§2), 0.1 deg assumed;
// - T_MF US calibration: 9.90 mm = |[-4.4267 4.3982 -7.6835]| (§3.5.3), 0.5 deg assumed;
// - T_FR phantom design: 1.0 mm, 0.5 deg — ASSUMED;
// - T_EG^-1 (from T_TR, the mock-probe calibration, and T_ET): 4.78 mm so that the naive sum
//   equals the report's 23.11 mm (the report lists no separate figure), 0.3 deg assumed.
// The measured figures already include their calibrations' rotation errors at the evaluated
// point, so the assumed rotations add to them: the budget is, if anything, pessimistic.
TEST(ErrorBudget, ReportGoalChainVersusNaiveSum) {
  const std::uint64_t seed = 2311;
  std::printf("seed %llu, 10000 samples\n", static_cast<unsigned long long>(seed));
  Eigen::Matrix3d r_et;
  r_et << -0.1019, 0.2707, -0.9838, 1.0241, 0.0198, -0.1156, 0.0254, -0.9902, -0.2682;
  Eigen::Matrix3d r_mf;
  r_mf << 0.2844, -0.2335, -0.9298, 0.8520, -0.3832, 0.3568, -0.4396, -0.8937, 0.0899;
  const Iso3 be =
      make_iso(exp_so3(Eigen::Vector3d(0.0, kPi / 2, 0.0)), Eigen::Vector3d(450, 0, 350));
  const Iso3 et = make_iso(nearest_rotation(r_et), Eigen::Vector3d(-318.2332, -17.1154, 280.6833));
  const Iso3 marker =
      make_iso(exp_so3(Eigen::Vector3d(0.3, -0.5, 0.2)), Eigen::Vector3d(30, 60, 450));
  const Iso3 mf = make_iso(nearest_rotation(r_mf), Eigen::Vector3d(17.2292, -191.5770, -36.6060));
  // The robot probe faces the freehand one across a 150 mm phantom: y and z flip.
  const Iso3 fr = make_iso(exp_so3(Eigen::Vector3d(kPi, 0, 0)), Eigen::Vector3d(0, 150, 0));
  const Iso3 eg_inv = make_iso(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, -80, 40));
  const std::vector<ChainLink> chain = {
      isotropic_link("T_BE robot", be, 0.05, 0.5),
      isotropic_link("T_ET hand-eye", et, 0.3, 6.70),
      isotropic_link("T_MARKER tracker", marker, 0.1, 0.23),
      isotropic_link("T_MF US calibration", mf, 0.5, 9.90),
      isotropic_link("T_FR phantom", fr, 0.5, 1.0),
      isotropic_link("T_EG^-1 mock probe+hand-eye", eg_inv, 0.3, 4.78)};
  const Eigen::Vector3d tip(0.0, 0.0, 0.0);  // the goal frame's origin
  const BudgetResult fo = propagate(chain, tip);
  const BudgetResult mc = monte_carlo(chain, tip, 10000, seed);
  ASSERT_TRUE(fo.ok) << fo.error;
  ASSERT_TRUE(mc.ok) << mc.error;
  print_table(chain, fo, mc);
  std::printf("report's sum of RMS values: 23.11 mm; this chain's RMS error: %.2f mm\n", fo.rms_mm);
  EXPECT_NEAR(fo.naive_sum_rms_mm, 23.11, 0.01);
  EXPECT_LT(fo.rms_mm, fo.naive_sum_rms_mm);
  EXPECT_GT(fo.rms_mm, 9.90);  // no smaller than its largest link
  EXPECT_NEAR(mc.rms_mm / fo.rms_mm, 1.0, 0.03);
  EXPECT_NEAR(sum(fo.contribution_mm2), fo.covariance_mm2.trace(), 1e-9);
  // The US calibration dominates.
  for (std::size_t k = 0; k < chain.size(); ++k) {
    if (k != 3) {
      EXPECT_GT(fo.contribution_mm2[3], fo.contribution_mm2[k]) << k;
    }
  }
}

TEST(ErrorBudget, InvalidInputIsRefused) {
  const Eigen::Vector3d p(1, 2, 3);
  auto expect_error = [](const BudgetResult& r, const char* word) {
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find(word), std::string::npos) << r.error;
    std::printf("  refused: %s\n", r.error.c_str());
  };
  expect_error(propagate({}, p), "empty");
  expect_error(monte_carlo({}, p, 100, 1), "empty");
  std::vector<ChainLink> chain = {isotropic_link("a", Iso3::Identity(), 0.1, 0.2)};
  chain[0].covariance(4, 4) = -1.0;
  expect_error(propagate(chain, p), "positive semi-definite");
  chain[0] = isotropic_link("a", Iso3::Identity(), 0.1, 0.2);
  chain[0].covariance(0, 5) = 0.5;
  expect_error(propagate(chain, p), "symmetric");
  chain[0] = isotropic_link("a", Iso3::Identity(), 0.1, 0.2);
  chain[0].covariance(2, 2) = std::nan("");
  expect_error(monte_carlo(chain, p, 100, 1), "non-finite covariance");
  chain[0] = isotropic_link("a", Iso3::Identity(), 0.1, 0.2);
  chain[0].nominal.linear() *= 2.0;
  expect_error(propagate(chain, p), "rigid");
  chain[0] = isotropic_link("a", Iso3::Identity(), 0.1, 0.2);
  expect_error(propagate(chain, Eigen::Vector3d(0, INFINITY, 0)), "input point");
  expect_error(monte_carlo(chain, p, 5, 1), "too few");
  EXPECT_TRUE(propagate(chain, p).ok);
}

}  // namespace
