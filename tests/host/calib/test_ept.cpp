// EPT peak alignment: the report's Table 2 scan (seed 001), synthetic Gaussian beam profiles
// with a known sub-sample peak (exact and with seeded noise), and the failure cases.
#include "calib/ept.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace sonoservo::host::calib {
namespace {

std::vector<double> scan_positions() {
  std::vector<double> z;
  for (int i = 0; i <= 16; ++i) z.push_back(-4.0 + 0.5 * i);
  return z;
}

// Seed 001, "Table 2. EPT experiment results": hydrophone peak-to-peak [mV] vs Z [mm].
const std::vector<double> kTable2 = {5.11, 5.89, 6.16, 6.46, 6.69, 6.99, 7.11, 7.61, 7.68,
                                     5.53, 5.70, 5.73, 5.03, 4.92, 4.30, 4.09, 3.81};

TEST(EptPeak, Table2PeaksNearZero) {
  const auto z = scan_positions();
  std::printf("[ept] Table 2 (seed 001): fit, half-window, peak [mm], value [mV], fit rms\n");
  for (const PeakFit fit : {PeakFit::kParabolic, PeakFit::kGaussian}) {
    for (const std::size_t hw : {std::size_t{1}, std::size_t{2}}) {
      const PeakResult r = find_peak(z, kTable2, fit, hw);
      ASSERT_TRUE(r.ok) << r.error;
      std::printf("  %-9s %zu %8.3f %7.3f %7.3f\n",
                  fit == PeakFit::kGaussian ? "gaussian" : "parabolic", hw, r.peak_position_mm,
                  r.peak_value, r.fit_rms);
      EXPECT_EQ(r.sample_index, 8u);
      EXPECT_EQ(r.fit, fit);
      if (hw == 1) {
        // The default 3-point fit: within one step of the visually aligned point (0 mm).
        EXPECT_LE(std::abs(r.peak_position_mm), 0.5);
        EXPECT_GE(r.peak_value, 7.68);
      } else {
        // A 5-point window is pulled towards the slower fall on the negative side (the
        // profile drops by 2.15 mV in one step after 0 mm): still within two steps.
        EXPECT_LE(std::abs(r.peak_position_mm), 1.0);
      }
    }
  }
  // The 3-point parabola by hand: vertex offset 0.5 h (y- - y+) / (y- - 2 y0 + y+).
  const PeakResult p = find_peak(z, kTable2, PeakFit::kParabolic);
  EXPECT_NEAR(p.peak_position_mm, 0.25 * (7.61 - 5.53) / (7.61 - 2 * 7.68 + 5.53), 1e-12);
  EXPECT_LT(p.fit_rms, 1e-12);
}

TEST(EptPeak, ScanDirectionDoesNotMatter) {
  auto z = scan_positions();
  auto v = kTable2;
  const PeakResult fwd = find_peak(z, v);
  std::reverse(z.begin(), z.end());
  std::reverse(v.begin(), v.end());
  const PeakResult rev = find_peak(z, v);
  ASSERT_TRUE(fwd.ok) << fwd.error;
  ASSERT_TRUE(rev.ok) << rev.error;
  EXPECT_NEAR(fwd.peak_position_mm, rev.peak_position_mm, 1e-12);
  EXPECT_EQ(rev.sample_index, 8u);
}

double beam(double z, double z0) {
  return 6.0 * std::exp(-(z - z0) * (z - z0) / (2.0 * 1.8 * 1.8));
}

TEST(EptPeak, SyntheticGaussianSubSamplePeak) {
  const auto z = scan_positions();
  const double z0 = 0.37;  // between the samples at 0.0 and 0.5
  std::vector<double> v;
  v.reserve(z.size());
  for (const double zi : z) v.push_back(beam(zi, z0));
  const PeakResult g = find_peak(z, v, PeakFit::kGaussian);
  const PeakResult p = find_peak(z, v, PeakFit::kParabolic);
  ASSERT_TRUE(g.ok) << g.error;
  ASSERT_TRUE(p.ok) << p.error;
  EXPECT_NEAR(g.peak_position_mm, z0, 1e-9);  // exact for a Gaussian
  EXPECT_NEAR(g.peak_value, 6.0, 1e-9);
  EXPECT_NEAR(p.peak_position_mm, z0, 0.05);  // parabola on a Gaussian: small bias
  std::printf("[ept] noise-free Gaussian, peak %.3f mm: gaussian %.6f, parabolic %.4f\n", z0,
              g.peak_position_mm, p.peak_position_mm);

  // Seeded noise: 2 % of the peak, additive, Gaussian; true peak drawn in [-0.5, 0.5].
  const std::uint64_t seed = 9001;
  const int trials = 300;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.02 * 6.0);
  std::uniform_real_distribution<double> where(-0.5, 0.5);
  std::printf("[ept] seed %llu, %d trials, beam sigma 1.8 mm, step 0.5 mm, noise 2 %%\n",
              static_cast<unsigned long long>(seed), trials);
  std::printf("  %-10s %3s %14s\n", "fit", "hw", "RMS error [mm]");
  for (const PeakFit fit : {PeakFit::kParabolic, PeakFit::kGaussian}) {
    for (const std::size_t hw : {std::size_t{1}, std::size_t{3}}) {
      std::mt19937_64 local(seed);
      double err2 = 0.0;
      for (int t = 0; t < trials; ++t) {
        const double zt = where(local);
        std::vector<double> noisy;
        noisy.reserve(z.size());
        for (const double zi : z) noisy.push_back(beam(zi, zt) + noise(local));
        const PeakResult r = find_peak(z, noisy, fit, hw);
        ASSERT_TRUE(r.ok) << r.error;
        err2 += (r.peak_position_mm - zt) * (r.peak_position_mm - zt);
      }
      const double rms = std::sqrt(err2 / trials);
      std::printf("  %-10s %3zu %14.4f\n", fit == PeakFit::kGaussian ? "gaussian" : "parabolic", hw,
                  rms);
      EXPECT_LT(rms, hw == 1 ? 0.25 : 0.12);
    }
  }
}

TEST(EptPeak, FailuresHaveAMessage) {
  auto z = scan_positions();
  std::vector<double> rising;
  rising.reserve(z.size());
  for (const double zi : z) rising.push_back(10.0 + zi);
  PeakResult r = find_peak(z, rising);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "ept: the peak is at the edge of the scan (z = 4.0 mm): extend the scan");
  EXPECT_EQ(r.sample_index, 16u);
  std::vector<double> falling(rising.rbegin(), rising.rend());
  r = find_peak(z, falling, PeakFit::kParabolic);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("(z = -4.0 mm): extend the scan"), std::string::npos) << r.error;

  const std::vector<double> two = {0.0, 1.0};
  r = find_peak(two, two);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("at least 3"), std::string::npos) << r.error;

  r = find_peak(z, two);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("paired"), std::string::npos) << r.error;

  auto shuffled = z;
  std::swap(shuffled[3], shuffled[4]);
  r = find_peak(shuffled, kTable2);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("not strictly monotonic"), std::string::npos) << r.error;
  auto repeated = z;
  repeated[5] = repeated[4];
  r = find_peak(repeated, kTable2);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("not strictly monotonic"), std::string::npos) << r.error;

  auto offset = kTable2;
  for (double& x : offset) x -= 5.0;  // some values now negative
  r = find_peak(z, offset, PeakFit::kGaussian);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("values > 0"), std::string::npos) << r.error;
  r = find_peak(z, offset, PeakFit::kParabolic);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_NEAR(r.peak_value, find_peak(z, kTable2, PeakFit::kParabolic).peak_value - 5.0, 1e-9);

  // A spike between two higher shoulders: the 5-point parabola opens upwards.
  const std::vector<double> spike_z = {0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0};
  const std::vector<double> spike = {1.0, 3.0, 0.5, 3.2, 0.5, 3.0, 1.0};
  r = find_peak(spike_z, spike, PeakFit::kParabolic, 2);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("do not form a peak"), std::string::npos) << r.error;

  auto bad = kTable2;
  bad[4] = std::nan("");
  r = find_peak(z, bad);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("non-finite"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace sonoservo::host::calib
