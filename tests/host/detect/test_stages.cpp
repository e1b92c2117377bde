// The detector's stages on synthetic inputs with known answers: the sampler, the surface and
// lateral centre of a column, the height-model fit, the ridge search and the two-ridge solve.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "detect/edge_solve.hpp"
#include "detect/ridges.hpp"
#include "detect/strip.hpp"
#include "detect/surface_fit.hpp"
#include "tracking/marker_pose.hpp"

namespace sonoservo::detect {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Sampler, ExactOnLinearFieldsAndRefusesOutside) {
  const std::array<std::size_t, 3> dims{10, 12, 14};
  const Eigen::Vector3d spacing(0.5, 1.0, 2.0);
  std::vector<std::uint8_t> v(dims[0] * dims[1] * dims[2]);
  for (std::size_t k = 0; k < dims[2]; ++k) {
    for (std::size_t j = 0; j < dims[1]; ++j) {
      for (std::size_t i = 0; i < dims[0]; ++i) {
        v[(k * dims[1] + j) * dims[0] + i] = static_cast<std::uint8_t>(2 * i + 3 * j + 5 * k);
      }
    }
  }
  const VolumeSampler s(v.data(), dims, spacing);
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.3, 2.7, 5.1), Eigen::Vector3d(4.5, 11.0, 26.0),
        Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(2.2, 6.6, 13.3)}) {
    const double expect = 2 * p.x() / 0.5 + 3 * p.y() / 1.0 + 5 * p.z() / 2.0;
    EXPECT_NEAR(s.at(p), expect, 1e-3) << p.transpose();
  }
  EXPECT_LT(s.at(Eigen::Vector3d(-0.01, 1, 1)), 0.0F);
  EXPECT_LT(s.at(Eigen::Vector3d(1, 1, 26.01)), 0.0F);
}

/// A volume (depth along z) with a bright horizontal band: Gaussian in depth around z_surface
/// and in y around y_centre (σ_y large = a plane).
std::vector<std::uint8_t> band(const std::array<std::size_t, 3>& dims, double z_surface,
                               double y_centre, double sigma_y) {
  std::vector<std::uint8_t> v(dims[0] * dims[1] * dims[2]);
  for (std::size_t k = 0; k < dims[2]; ++k) {
    for (std::size_t j = 0; j < dims[1]; ++j) {
      for (std::size_t i = 0; i < dims[0]; ++i) {
        const double dz = 0.9 * static_cast<double>(k) - z_surface;
        const double dy = 0.9 * static_cast<double>(j) - y_centre;
        const double g =
            std::exp(-0.5 * dz * dz / 0.36) * std::exp(-0.5 * dy * dy / (sigma_y * sigma_y));
        v[(k * dims[1] + j) * dims[0] + i] = static_cast<std::uint8_t>(std::lround(20 + 200 * g));
      }
    }
  }
  return v;
}

TEST(Strip, SurfaceHeightAndLateralCentreAreSubVoxel) {
  const std::array<std::size_t, 3> dims{60, 30, 40};
  const Eigen::Vector3d sp = Eigen::Vector3d::Constant(0.9);
  double worst_h = 0.0;
  double worst_x = 0.0;
  for (double z_s : {15.0, 15.2, 15.45, 15.7}) {  // surface at sub-voxel offsets
    const double y0 = 13.0 + 0.3;
    const std::vector<std::uint8_t> v = band(dims, z_s, y0, 1.0);
    const VolumeSampler s(v.data(), dims, sp);
    // Axis along x, 3 mm deeper than the surface, 0.6 mm beside the band's centre line.
    const Eigen::Vector3d depth = Eigen::Vector3d::UnitZ();
    const SliceFrame f = SliceFrame::on_axis(Eigen::Vector3d(5.0, y0 + 0.6, z_s + 3.0),
                                             Eigen::Vector3d::UnitX(), depth);
    StripParams p;
    p.step_mm = 0.3;
    p.u_min_mm = 0.0;
    p.u_max_mm = 40.0;
    p.v_min_mm = 0.5;
    p.v_max_mm = 6.0;
    p.min_peak = 50.0F;
    std::vector<Column> cols;
    std::vector<float> scratch;
    sample_columns(s, f, p, cols, scratch);
    ASSERT_EQ(cols.size(), 134U);
    const double expect_lateral =
        (Eigen::Vector3d(0, y0, 0) - Eigen::Vector3d(0, y0 + 0.6, 0)).dot(f.x);
    for (const Column& c : cols) {
      ASSERT_TRUE(c.surface && c.lateral) << c.u_mm;
      worst_h = std::max(worst_h, std::abs(c.height_mm - 3.0));
      worst_x = std::max(worst_x, std::abs(c.lateral_mm - expect_lateral));
      EXPECT_LT(c.edge_ratio, 0.5F);  // narrow band: dark at the profile's ends
    }
  }
  std::printf("worst surface height error %.3f mm, lateral %.3f mm\n", worst_h, worst_x);
  EXPECT_LT(worst_h, 0.05);
  EXPECT_LT(worst_x, 0.1);
}

TEST(Strip, ASheetIsBrightAtBothEnds) {
  const std::array<std::size_t, 3> dims{40, 30, 40};
  const std::vector<std::uint8_t> v = band(dims, 15.0, 13.0, 100.0);  // uniform in y: a sheet
  const VolumeSampler s(v.data(), dims, Eigen::Vector3d::Constant(0.9));
  const SliceFrame f = SliceFrame::on_axis(Eigen::Vector3d(5.0, 13.0, 18.0),
                                           Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  StripParams p;
  p.u_max_mm = 20.0;
  p.v_min_mm = 0.5;
  std::vector<Column> cols;
  std::vector<float> scratch;
  sample_columns(s, f, p, cols, scratch);
  ASSERT_FALSE(cols.empty());
  for (const Column& c : cols) EXPECT_GT(c.edge_ratio, 0.9F);
}

/// Columns of a shaft (surface a + b·u), the marker window [s, s + 25] one step higher, the
/// cannula region beyond s + 28 random; seeded noise.
std::vector<Column> shaft_columns(double a, double b, double s, double c, double e,
                                  std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 0.05);
  std::uniform_real_distribution<double> junk(-2.0, 2.0);
  std::vector<Column> cols;
  for (int i = 0; i <= 400; ++i) {
    Column col;
    col.u_mm = static_cast<float>(0.3 * i);
    const double u = col.u_mm;
    const double z = u - s;
    double h = a + b * u + ((z >= 0 && z <= 25.0) ? 1.0 : 0.0) + n(rng);
    if (z > 28.0) h = junk(rng);
    col.height_mm = static_cast<float>(h);
    col.lateral_mm = static_cast<float>(c + e * u + n(rng));
    col.surface = col.lateral = true;
    col.peak = 100.0F;
    cols.push_back(col);
  }
  return cols;
}

TEST(SurfaceFit, RecoversTheShaftLineAndTheMarkerWindow) {
  const std::uint64_t seed = 31;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  const std::vector<Column> cols = shaft_columns(2.6, -0.004, 61.3, 0.4, 0.002, seed);
  const SurfaceProfile prof{1.0, 25.0, 28.0};
  const SurfaceFit f = fit_surface(cols, prof, 0.0, 120.0 - 25.0, 1.0);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.s_mm, 61.3, 0.2);
  EXPECT_NEAR(f.a_mm, 2.6, 0.03);
  EXPECT_NEAR(f.b, -0.004, 0.0005);
  EXPECT_NEAR(f.marker_step_mm, 1.0, 0.05);
  EXPECT_LT(f.rms_mm, 0.08);
  ASSERT_TRUE(f.lateral_ok);
  EXPECT_NEAR(f.c_mm, 0.4, 0.03);
  EXPECT_NEAR(f.e, 0.002, 0.0005);
  // Too few columns: no fit.
  EXPECT_FALSE(fit_surface(std::span<const Column>(cols.data(), 5), prof, 0, 10, 1.0).ok);
}

TEST(Ridges, FindsBumpsIncludingOneOnTheEndAndMergesCloseOnes) {
  SurfaceFit fit;
  fit.ok = true;
  fit.a_mm = 2.5;
  fit.s_mm = 30.0;
  const SurfaceProfile prof{1.0, 25.0, 28.0};
  auto columns = [&](std::initializer_list<double> ridges_z) {
    std::vector<Column> cols;
    for (int i = 0; i <= 300; ++i) {
      Column c;
      c.u_mm = static_cast<float>(0.3 * i);
      const double z = c.u_mm - fit.s_mm;
      double h = 2.5 + ((z >= 0 && z <= 25) ? 1.0 : 0.0);
      for (double r : ridges_z) {
        if (z >= 0 && z <= 25) h += 0.5 * std::exp(-0.5 * (z - r) * (z - r) / 0.16);
      }
      c.height_mm = static_cast<float>(h);
      c.peak = 100.0F;
      c.surface = true;
      cols.push_back(c);
    }
    return cols;
  };
  RidgeOptions o;
  o.signal = RidgeSignal::kHeight;
  o.min_height_mm = 0.1;
  std::vector<float> scratch;
  const std::vector<Column> three = columns({21.0, 12.4, 4.07});
  RidgeSearch r = find_ridges(three, fit, prof, o, scratch);
  ASSERT_EQ(r.found, 3);
  std::array<double, 3> u{r.u_mm[0], r.u_mm[1], r.u_mm[2]};
  std::sort(u.begin(), u.end());
  EXPECT_NEAR(u[0], 34.07, 0.05);
  EXPECT_NEAR(u[1], 42.4, 0.05);
  EXPECT_NEAR(u[2], 51.0, 0.05);
  // A ridge on the sleeve's very start still stands out above the shaft beyond it.
  const std::vector<Column> edge = columns({21.0, 12.4, 0.2});
  r = find_ridges(edge, fit, prof, o, scratch);
  ASSERT_EQ(r.found, 3);
  // Two bumps 1 mm apart are one ridge (min gap 2 mm).
  const std::vector<Column> close = columns({21.0, 12.0, 13.0});
  r = find_ridges(close, fit, prof, o, scratch);
  EXPECT_EQ(r.found, 2);
}

TEST(EdgeSolve, TwoRidgesAndTheWindowGiveThetaWhenTheThirdIsOnAnEnd) {
  const tracking::MarkerModel m = tracking::MarkerModel::paper();
  for (const double theta_deg : {266.0, 270.0, 274.0, 206.0, 210.0, 214.0}) {
    const double theta = theta_deg * kDeg;
    const double t = 40.0;
    const tracking::RidgeVector l = tracking::ridge_positions(m, theta, t);
    // Drop the ridge that sits on a sleeve end.
    const int missing = (l[2] - t < 1.2) ? 2 : 0;
    std::vector<double> two;
    for (int i = 0; i < 3; ++i) {
      if (i != missing) two.push_back(l[i]);
    }
    const EdgeSolve e = solve_with_window(m, two, t);
    std::printf("theta %.0f: ambiguity %.3f\n", theta_deg, e.ambiguity);
    ASSERT_TRUE(e.ok) << theta_deg << " ambiguity " << e.ambiguity;
    EXPECT_NEAR(tracking::angle_difference_rad(e.theta_rad, theta) / kDeg, 0.0, 0.05) << theta_deg;
    EXPECT_NEAR(e.t_mm, t, 1e-3);
    EXPECT_EQ(e.missing_ridge, missing);
  }
}

TEST(EdgeSolve, RefusesWhenNoRidgeCanBeOnAnEnd) {
  const tracking::MarkerModel m = tracking::MarkerModel::paper();
  // θ = 60°: every ridge is well inside the sleeve; with one dropped, no hypothesis puts the
  // missing one on an end and agrees with the window.
  const tracking::RidgeVector l = tracking::ridge_positions(m, 60 * kDeg, 40.0);
  const std::vector<double> two{l[0], l[1]};
  const EdgeSolve e = solve_with_window(m, two, 40.0);
  EXPECT_FALSE(e.ok && std::abs(tracking::angle_difference_rad(e.theta_rad, 60 * kDeg)) > 0.2);
  EXPECT_FALSE(solve_with_window(m, std::vector<double>{l[0]}, 40.0).ok);  // one ridge: never
}

}  // namespace
}  // namespace sonoservo::detect
