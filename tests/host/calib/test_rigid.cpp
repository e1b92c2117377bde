// The rigid-transform helpers of calib/rigid.hpp against closed forms, including the awkward
// angles (0 and pi) where the rotation-vector map is singular or ambiguous.
#include "calib/rigid.hpp"
#include "calib_test_support.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <random>

namespace {

using sonoservo::host::calib::test::seeded;

using sonoservo::host::calib::exp_so3;
using sonoservo::host::calib::Iso3;
using sonoservo::host::calib::log_so3;
using sonoservo::host::calib::make_iso;
using sonoservo::host::calib::nearest_rotation;
using sonoservo::host::calib::rotation_distance;
using sonoservo::host::calib::skew;

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d random_axis(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d a(n(rng), n(rng), n(rng));
  return a.normalized();
}

double orthonormality(const Eigen::Matrix3d& r) {
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
}

TEST(Rigid, ExpLogRoundTripRandom) {
  std::mt19937_64 rng = seeded(0x51D0'0001);
  std::uniform_real_distribution<double> angle(0.0, kPi - 1e-6);
  double worst = 0.0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d w = random_axis(rng) * angle(rng);
    const Eigen::Matrix3d r = exp_so3(w);
    ASSERT_LT(orthonormality(r), 1e-14);
    ASSERT_NEAR(r.determinant(), 1.0, 1e-14);
    worst = std::max(worst, (log_so3(r) - w).norm());
  }
  std::printf("exp/log round trip, 500 random angles in [0, pi - 1e-6): worst |dw| = %.3g rad\n",
              worst);
  EXPECT_LT(worst, 1e-9);
}

TEST(Rigid, ExpLogNearZero) {
  EXPECT_TRUE(exp_so3(Eigen::Vector3d::Zero()).isIdentity(0.0));
  EXPECT_LT(log_so3(Eigen::Matrix3d::Identity()).norm(), 1e-15);
  std::mt19937_64 rng = seeded(0x51D0'0002);
  for (const double a : {1e-16, 1e-12, 1e-9, 1e-6, 1e-3}) {
    const Eigen::Vector3d w = random_axis(rng) * a;
    const Eigen::Matrix3d r = exp_so3(w);
    EXPECT_LT(orthonormality(r), 1e-14) << "angle " << a;
    // First order: exp(w) = I + [w]x + O(|w|^2).
    EXPECT_LT((r - Eigen::Matrix3d::Identity() - skew(w)).norm(), a * a + 1e-16) << "angle " << a;
    EXPECT_LT((log_so3(r) - w).norm(), 1e-15 + 1e-9 * a) << "angle " << a;
  }
}

TEST(Rigid, ExpLogNearPi) {
  std::mt19937_64 rng = seeded(0x51D0'0003);
  for (const double eps : {1e-3, 1e-6, 1e-9}) {
    const Eigen::Vector3d w = random_axis(rng) * (kPi - eps);
    const Eigen::Matrix3d r = exp_so3(w);
    const Eigen::Vector3d back = log_so3(r);
    EXPECT_LE(back.norm(), kPi + 1e-12);
    EXPECT_NEAR(back.norm(), kPi - eps, 1e-9) << "pi - " << eps;
    // The rotation, not necessarily the vector, must survive (w and -w are close at pi).
    EXPECT_LT((exp_so3(back) - r).norm(), 1e-8) << "pi - " << eps;
  }
  // Exactly pi: log is w or -w; either reproduces R and has angle pi.
  const Eigen::Vector3d axis = random_axis(rng);
  const Eigen::Matrix3d r = exp_so3(axis * kPi);
  const Eigen::Vector3d back = log_so3(r);
  EXPECT_NEAR(back.norm(), kPi, 1e-9);
  EXPECT_NEAR(std::abs(back.normalized().dot(axis)), 1.0, 1e-9);
  EXPECT_LT((exp_so3(back) - r).norm(), 1e-9);
}

TEST(Rigid, RotationDistance) {
  std::mt19937_64 rng = seeded(0x51D0'0004);
  std::printf("rotation_distance: angle, |error| [rad]\n");
  for (const double a : {0.0, 1e-8, 1e-6, 1e-3, 0.5, 2.0, kPi - 1e-4, kPi}) {
    const Eigen::Matrix3d ra = exp_so3(random_axis(rng) * 1.3);
    const Eigen::Matrix3d rb = ra * exp_so3(random_axis(rng) * a);
    const double d = rotation_distance(ra, rb);
    std::printf("  %-12.6g %.3g\n", a, std::abs(d - a));
    // The atan2 form is exact near 0 (acos of the trace alone would give ~3e-8 for equal
    // rotations) and near pi.
    EXPECT_NEAR(d, a, 1e-12) << "angle " << a;
    EXPECT_NEAR(rotation_distance(rb, ra), d, 1e-12);
  }
}

TEST(Rigid, NearestRotationOfPerturbedMatrix) {
  std::mt19937_64 rng = seeded(0x51D0'0005);
  std::normal_distribution<double> noise(0.0, 1e-3);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Matrix3d r = exp_so3(random_axis(rng) * 2.0);
    EXPECT_LT((nearest_rotation(r) - r).norm(), 1e-13);
    Eigen::Matrix3d m = r;
    for (int k = 0; k < 9; ++k) m(k / 3, k % 3) += noise(rng);
    const Eigen::Matrix3d q = nearest_rotation(m);
    EXPECT_LT(orthonormality(q), 1e-13);
    EXPECT_NEAR(q.determinant(), 1.0, 1e-13);
    EXPECT_LT(rotation_distance(q, r), 1e-2);
    // Frobenius-nearest: no nearby rotation is closer to m.
    for (int k = 0; k < 6; ++k) {
      const Eigen::Matrix3d other = q * exp_so3(random_axis(rng) * 1e-4);
      EXPECT_LT((m - q).norm(), (m - other).norm() + 1e-15);
    }
  }
}

TEST(Rigid, NearestRotationOfReflection) {
  std::mt19937_64 rng = seeded(0x51D0'0006);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Matrix3d r = exp_so3(random_axis(rng) * 1.1);
    const Eigen::Matrix3d m = r * Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
    ASSERT_NEAR(m.determinant(), -1.0, 1e-12);
    const Eigen::Matrix3d q = nearest_rotation(m);
    EXPECT_NEAR(q.determinant(), 1.0, 1e-12);
    EXPECT_LT(orthonormality(q), 1e-12);
    // min |M - Q|_F over rotations of an orthogonal M with det -1 is 2 (one axis flipped).
    EXPECT_NEAR((m - q).norm(), 2.0, 1e-9);
  }
}

TEST(Rigid, SkewAndMakeIso) {
  const Eigen::Vector3d v(1.5, -2.0, 0.25);
  const Eigen::Vector3d u(-0.3, 4.0, 7.0);
  EXPECT_LT((skew(v) * u - v.cross(u)).norm(), 1e-14);
  EXPECT_EQ((skew(v).transpose() + skew(v)).norm(), 0.0);
  EXPECT_LT((skew(v) * v).norm(), 1e-14);
  const Eigen::Matrix3d r = exp_so3(Eigen::Vector3d(0.1, 0.2, 0.3));
  const Iso3 t = make_iso(r, Eigen::Vector3d(10.0, 20.0, 30.0));
  EXPECT_TRUE(t.linear().isApprox(r, 0.0));
  EXPECT_EQ(t.translation(), Eigen::Vector3d(10.0, 20.0, 30.0));
  EXPECT_LT((t * u - (r * u + Eigen::Vector3d(10.0, 20.0, 30.0))).norm(), 1e-13);
  EXPECT_EQ(t.matrix().row(3), Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0));
}

}  // namespace
