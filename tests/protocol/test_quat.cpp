#include "sonoservo/protocol/quat.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace sonoservo::protocol {
namespace {

// Rotation angle between two unit quaternions, from the chord (well conditioned for small
// angles, unlike acos of the dot product): angle = 4 asin(min(|a−b|, |a+b|) / 2).
double angle_between(const QuatWxyz& a, const QuatWxyz& b) {
  double dm = 0.0, dp = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    dm += (static_cast<double>(a[i]) - b[i]) * (static_cast<double>(a[i]) - b[i]);
    dp += (static_cast<double>(a[i]) + b[i]) * (static_cast<double>(a[i]) + b[i]);
  }
  return 4.0 * std::asin(std::min(std::sqrt(std::min(dm, dp)) / 2.0, 1.0));
}

TEST(Quat, RandomRoundTripWithinResolution) {
  const unsigned seed = 20261213;
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.F, 1.F);
  double worst = 0.0;
  for (int trial = 0; trial < 20000; ++trial) {
    QuatWxyz q{n(rng), n(rng), n(rng), n(rng)};
    const float norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (float& c : q) c /= norm;
    PackedQuat p;
    ASSERT_EQ(pack_quat(q, p), Reason::kNone);
    QuatWxyz back{};
    ASSERT_EQ(unpack_quat(p, back), Reason::kNone);
    worst = std::max(worst, angle_between(q, back));
  }
  EXPECT_LT(worst, 1e-4) << "worst angular error [rad]";
}

TEST(Quat, SignIsCanonical) {
  PackedQuat a, b;
  ASSERT_EQ(pack_quat({0.F, 0.F, -1.F, 0.F}, a), Reason::kNone);
  ASSERT_EQ(pack_quat({0.F, 0.F, 1.F, 0.F}, b), Reason::kNone);
  EXPECT_EQ(a.dropped_index, 2);
  EXPECT_EQ(a.small, b.small);
}

TEST(Quat, RefusesNonFiniteAndNonUnit) {
  PackedQuat p;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(pack_quat({nan, 0.F, 0.F, 0.F}, p), Reason::kNotFinite);
  EXPECT_EQ(pack_quat({1.F, inf, 0.F, 0.F}, p), Reason::kNotFinite);
  EXPECT_EQ(pack_quat({0.F, 0.F, 0.F, 0.F}, p), Reason::kOutOfRange);
  EXPECT_EQ(pack_quat({2.F, 0.F, 0.F, 0.F}, p), Reason::kOutOfRange);
}

TEST(Quat, UnpackRefusesImpossibleComponents) {
  PackedQuat p;
  p.small = {32767, 32767, 32767};  // each ~0.707: squares sum to 1.5
  QuatWxyz q{};
  EXPECT_EQ(unpack_quat(p, q), Reason::kOutOfRange);
  p.small = {0, 0, 0};
  p.dropped_index = 4;
  EXPECT_EQ(unpack_quat(p, q), Reason::kOutOfRange);
}

}  // namespace
}  // namespace sonoservo::protocol
