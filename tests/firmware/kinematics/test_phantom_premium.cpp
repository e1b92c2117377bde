// PHANToM Premium 1.5: Çavuşoğlu et al.'s model, closed-form IK, branch choice, limits.
#include <gtest/gtest.h>

#include <array>

#include "kinematics/phantom_premium.hpp"
#include "kinematics_test_util.hpp"

namespace sonoservo::fw {
namespace {

using namespace kintest;

constexpr double kL = 209.55;  // l1 = l2 [mm]

JointVector joints(double q1, double q2, double q3) {
  JointVector q = JointVector::Zero();
  q.head<3>() << q1, q2, q3;
  return q;
}

IkTarget at(const Eigen::Vector3d& p) {
  IkTarget t;
  t.position_mm = p;
  return t;
}

/// Wide ranges: every one of the four branches is admissible.
KinematicsConfig wide_config() {
  KinematicsConfig c = phantom_config();
  for (std::size_t i = 0; i < 3; ++i) set_range(c, i, -2.0 * kPi, 2.0 * kPi);
  return c;
}

TEST(PhantomPremium, ForwardHandComputed) {
  const PhantomPremium15Kinematics k(phantom_config());
  // Origin at the shoulder. p = (sin q1 · R, l1 sin q2 − l2 cos q3, cos q1 · R),
  // R = l1 cos q2 + l2 sin q3.
  // q = 0: R = l1 = 209.55 → p = (0, −l2, l1) = (0, −209.55, 209.55).
  EXPECT_TRUE(k.forward(joints(0, 0, 0)).position_mm.isApprox(Eigen::Vector3d(0, -kL, kL), 1e-14));
  // q = (π/2, 0, π/2): R = l1 + l2 = 419.1, y = 0 − l2 cos(π/2) = 0 → p = (419.1, 0, 0).
  const Eigen::Vector3d p2 = k.forward(joints(kPi / 2, 0, kPi / 2)).position_mm;
  EXPECT_NEAR(p2.x(), 419.1, 1e-12);
  EXPECT_NEAR(p2.y(), 0.0, 1e-12);
  EXPECT_NEAR(p2.z(), 0.0, 1e-12);
  // q = (0, π/2, 0): R = 0, y = l1 − l2 = 0 → folded onto the shoulder, p = 0.
  EXPECT_LT(k.forward(joints(0, kPi / 2, 0)).position_mm.norm(), 1e-12);
  // q = (−π/6, π/6, π/3): R = l1 cos 30° + l2 sin 60° = 209.55 · √3 = 362.951246726…,
  // x = sin(−30°) R = −181.475623363…, y = l1/2 − l2/2 = 0, z = cos(30°) R = 1.5 · 209.55
  // = 314.325.
  const Eigen::Vector3d p4 = k.forward(joints(-kPi / 6, kPi / 6, kPi / 3)).position_mm;
  EXPECT_NEAR(p4.x(), -181.47562336302911, 1e-10);
  EXPECT_NEAR(p4.y(), 0.0, 1e-10);
  EXPECT_NEAR(p4.z(), 314.325, 1e-10);
  EXPECT_TRUE(
      k.forward(joints(0.1, 0.2, 0.3)).orientation.isApprox(Eigen::Quaterniond::Identity()));
}

TEST(PhantomPremium, CavusogluFrameWithBaseOffset) {
  KinematicsConfig c = phantom_config();
  c.base_offset_mm = PhantomPremium15Kinematics::cavusoglu_base_offset_mm(kL, kL);
  const PhantomPremium15Kinematics k(c);
  // The paper's frame has its origin at the wrist at q = 0.
  EXPECT_LT(k.forward(joints(0, 0, 0)).position_mm.norm(), 1e-12);
  // And the paper's equations, literally.
  Rng rng("PhantomPremium.CavusogluFrameWithBaseOffset", 7);
  for (int s = 0; s < 100; ++s) {
    const JointVector q = rng.joints(c);
    const double q1 = q(0), q2 = q(1), q3 = q(2);
    const Eigen::Vector3d paper(std::sin(q1) * (kL * std::cos(q2) + kL * std::sin(q3)),
                                kL - kL * std::cos(q3) + kL * std::sin(q2),
                                -kL + std::cos(q1) * (kL * std::cos(q2) + kL * std::sin(q3)));
    EXPECT_LT((k.forward(q).position_mm - paper).norm(), 1e-12);
  }
}

TEST(PhantomPremium, RoundTripRandomWithinLimits) {
  KinematicsConfig c = phantom_config();
  c.base_offset_mm = Eigen::Vector3d(10.0, -20.0, 30.0);
  const PhantomPremium15Kinematics k(c);
  Rng rng("PhantomPremium.RoundTripRandomWithinLimits", 20240601);
  int near_singular = 0;
  double worst_mm = 0.0;
  for (int s = 0; s < 2000; ++s) {
    const JointVector q = rng.joints(c);
    const JointVector seed = (s % 2 == 0) ? rng.near(c, q, 0.2, 0.0) : rng.joints(c);
    JointVector out;
    const IkResult r = k.inverse(at(k.forward(q).position_mm), seed, out);
    ASSERT_TRUE(solved(r.status)) << name(r.status) << " sample " << s;
    if (r.status == IkStatus::kNearSingular) ++near_singular;
    const double err = (k.forward(out).position_mm - k.forward(q).position_mm).norm();
    worst_mm = std::max(worst_mm, err);
    EXPECT_LT(err, 1e-6) << "sample " << s;
    EXPECT_NEAR(r.position_error_mm, err, 1e-12);
    EXPECT_TRUE(within_ranges(c, out));
    // q itself is an admissible solution: the one chosen is at least as near the seed.
    EXPECT_LE((out - seed).norm(), (q - seed).norm() + 1e-9) << "sample " << s;
  }
  std::printf("[ kinematics ] worst position error %.3g mm, %d near-singular\n", worst_mm,
              near_singular);
}

TEST(PhantomPremium, PicksBranchNearestSeed) {
  const KinematicsConfig c = wide_config();
  const PhantomPremium15Kinematics k(c);
  const JointVector q = joints(0.3, 0.4, 0.9);
  const Eigen::Vector3d p = k.forward(q).position_mm;
  std::array<Eigen::Vector3d, 4> sol{};
  ASSERT_EQ(k.all_solutions(p, q, sol), 4U);
  for (std::size_t a = 0; a < 4; ++a) {
    // Each branch reaches p, and the four are distinct.
    EXPECT_LT((k.forward(joints(sol[a](0), sol[a](1), sol[a](2))).position_mm - p).norm(), 1e-9);
    for (std::size_t b = a + 1; b < 4; ++b) EXPECT_GT((sol[a] - sol[b]).norm(), 0.1);
  }
  Rng rng("PhantomPremium.PicksBranchNearestSeed", 3);
  for (std::size_t a = 0; a < 4; ++a) {
    for (int s = 0; s < 50; ++s) {
      const JointVector branch = joints(sol[a](0), sol[a](1), sol[a](2));
      // A seed near the branch, shifted by whole turns on some joints.
      JointVector seed = rng.near(c, branch, 0.1, 0.0);
      seed(s % 3) += (s % 2 == 0 ? 1.0 : -1.0) * 2.0 * kPi * (s % 5 == 0 ? 1.0 : 0.0);
      JointVector out;
      const IkResult r = k.inverse(at(p), seed, out);
      ASSERT_TRUE(solved(r.status));
      JointVector expected = branch;
      for (Eigen::Index i = 0; i < 3; ++i) {
        expected(i) += 2.0 * kPi * std::round((seed(i) - expected(i)) / (2.0 * kPi));
      }
      if (!within_ranges(c, expected)) continue;  // that turn is outside the ±2π ranges
      EXPECT_LT((out - expected).norm(), 1e-9) << "branch " << a << " sample " << s;
    }
  }
}

TEST(PhantomPremium, UnreachableTargets) {
  const PhantomPremium15Kinematics k(phantom_config());
  const JointVector seed = joints(0.1, 0.2, 0.3);
  JointVector out;
  // Beyond l1 + l2 = 419.1 mm from the shoulder.
  EXPECT_EQ(k.inverse(at(Eigen::Vector3d(0, 0, 419.2)), seed, out).status, IkStatus::kUnreachable);
  EXPECT_EQ(out, seed);
  EXPECT_EQ(k.inverse(at(Eigen::Vector3d(300, 300, 0)), seed, out).status, IkStatus::kUnreachable);
  EXPECT_EQ(k.inverse(at(Eigen::Vector3d(std::nan(""), 0, 100)), seed, out).status,
            IkStatus::kUnreachable);
  EXPECT_EQ(out, seed);
  // Unequal links leave a hole around the shoulder: |P| < |l1 − l2|.
  KinematicsConfig c = wide_config();
  c.l2_mm = 150.0;
  const PhantomPremium15Kinematics k2(c);
  EXPECT_EQ(k2.inverse(at(Eigen::Vector3d(0, 10, 40)), seed, out).status, IkStatus::kUnreachable);
  // Exactly at full stretch is reachable (singular).
  const IkResult r = k.inverse(at(Eigen::Vector3d(0, 0, 419.1)), seed, out);
  EXPECT_EQ(r.status, IkStatus::kNearSingular);
  EXPECT_LT(r.position_error_mm, 1e-6);
}

TEST(PhantomPremium, JointLimitTargets) {
  const KinematicsConfig c = phantom_config();  // q1 ∈ [−1, 1]
  const PhantomPremium15Kinematics k(c);
  const JointVector seed = joints(0.0, 0.5, 0.5);
  JointVector out;
  // Straight behind the q1 axis (q1 = ±π, or R < 0 with q1 = 0 but then q2, q3 leave range).
  const IkResult r = k.inverse(at(Eigen::Vector3d(0.0, -100.0, -250.0)), seed, out);
  EXPECT_EQ(r.status, IkStatus::kJointLimit);
  EXPECT_EQ(out, seed);
  // Reachable with q1 = 1.2 rad only (beyond the 1 rad limit).
  const PhantomPremium15Kinematics wide(wide_config());
  const Eigen::Vector3d p = wide.forward(joints(1.2, 0.4, 0.6)).position_mm;
  EXPECT_EQ(k.inverse(at(p), seed, out).status, IkStatus::kJointLimit);
  // On the limit itself is inside.
  const Eigen::Vector3d p_edge = wide.forward(joints(1.0, 0.4, 0.6)).position_mm;
  EXPECT_TRUE(solved(k.inverse(at(p_edge), seed, out).status));
  EXPECT_NEAR(out(0), 1.0, 1e-9);
}

TEST(PhantomPremium, JacobianMatchesFiniteDifferences) {
  const KinematicsConfig c = phantom_config();
  const PhantomPremium15Kinematics k(c);
  Rng rng("PhantomPremium.JacobianMatchesFiniteDifferences", 5);
  for (int s = 0; s < 200; ++s) {
    const JointVector q = rng.joints(c);
    const auto j = k.position_jacobian(q);
    const auto jn = numeric_jacobian(k, q, 1e-6);
    EXPECT_LT((j - jn).cwiseAbs().maxCoeff(), 1e-5) << "sample " << s;
    EXPECT_TRUE(j.rightCols<5>().isZero());
  }
}

TEST(PhantomPremium, DirectionAndOrientationUnsupported) {
  const PhantomPremium15Kinematics k(phantom_config());
  const JointVector seed = joints(0.1, 0.2, 0.3);
  IkTarget t = at(k.forward(seed).position_mm);
  t.has_direction = true;
  JointVector out;
  EXPECT_EQ(k.inverse(t, seed, out).status, IkStatus::kUnsupported);
  t.has_direction = false;
  t.has_orientation = true;
  EXPECT_EQ(k.inverse(t, seed, out).status, IkStatus::kUnsupported);
  EXPECT_EQ(out, seed);
}

TEST(PhantomPremium, SingularPointsAndBadSeedsStayFinite) {
  const PhantomPremium15Kinematics k(wide_config());
  JointVector out;
  // On the q1 axis (x = z = 0): q1 keeps the seed's value.
  const JointVector seed = joints(0.7, 0.2, 0.3);
  IkResult r = k.inverse(at(Eigen::Vector3d(0, 100, 0)), seed, out);
  ASSERT_TRUE(solved(r.status));
  EXPECT_EQ(r.status, IkStatus::kNearSingular);
  EXPECT_NEAR(out(0), 0.7, 1e-12);
  EXPECT_LT(r.position_error_mm, 1e-9);
  // At the shoulder itself (l1 = l2: folded, q2 free).
  r = k.inverse(at(Eigen::Vector3d(0, 0, 0)), seed, out);
  ASSERT_TRUE(solved(r.status));
  EXPECT_LT(r.position_error_mm, 1e-9);
  EXPECT_TRUE(out.allFinite());
  // A NaN seed still gives a finite solution.
  JointVector bad = seed;
  bad(1) = std::nan("");
  r = k.inverse(at(k.forward(seed).position_mm), bad, out);
  ASSERT_TRUE(solved(r.status));
  EXPECT_TRUE(out.allFinite());
  EXPECT_LT(r.position_error_mm, 1e-9);
}

}  // namespace
}  // namespace sonoservo::fw
