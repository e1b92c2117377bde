// Pointer ultrasound calibration (calib/us_pointer.hpp) against synthetic ground truth built
// like report 001 §3.5: probe fixed in a water tank, a tracked pointer tip placed at 60 points
// over the B-mode image, MicronTracker noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <vector>

#include "calib/rigid.hpp"
#include "calib/us_pointer.hpp"

namespace {

using namespace sonoservo::host::calib;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Noise model (report 001 §2 / §3.5): tracker 0.23 mm RMS (3D) on the tip and on the probe
// marker position, 0.1 deg RMS (angle) on the marker rotation, 0.75 px per image axis at
// 0.15 mm/px, and the tip's distance from the image's mid-plane (beam thickness) 0.5 mm SD.
struct Noise {
  double tip_mm = 0.23;
  double marker_mm = 0.23;
  double marker_deg = 0.1;
  double pixel_px = 0.75;
  double elevation_mm = 0.5;
};

struct Truth {
  Iso3 marker_image;
  double sx = 0.15;
  double sy = 0.15;
  Iso3 ref_marker;  // the fixed probe
};

struct Data {
  std::vector<Eigen::Vector3d> tip_ref;
  std::vector<Iso3> ref_marker;
  std::vector<Eigen::Vector2d> pixels;
  double theory_var_mm2 = 0.0;  // mean per-point 3D noise variance of the residual
};

// T_marker_image close to the one the report found (§3.5.3), its rotation orthonormalised.
Truth make_truth() {
  Truth t;
  Eigen::Matrix3d r;
  r << 0.2844, -0.2335, -0.9298, 0.8520, -0.3832, 0.3568, -0.4396, -0.8937, 0.0899;
  t.marker_image = make_iso(nearest_rotation(r), Eigen::Vector3d(17.2292, -191.5770, -36.6060));
  t.ref_marker = make_iso(exp_so3(Eigen::Vector3d(0.3, -0.5, 0.2)), Eigen::Vector3d(30, 60, 450));
  return t;
}

Eigen::Vector3d iso_noise(std::mt19937_64& rng, double rms) {
  std::normal_distribution<double> n(0.0, rms / std::sqrt(3.0));
  return {n(rng), n(rng), n(rng)};
}

// n observations; the medium has c_medium (the scanner assumes 1540 m/s). moving: the probe
// takes a new pose for every observation instead of staying fixed.
Data make_data(const Truth& t, const Noise& nz, std::size_t n, double c_medium,
               std::mt19937_64& rng, bool moving = false) {
  std::uniform_real_distribution<double> u_px(-180.0, 180.0);
  std::uniform_real_distribution<double> v_px(60.0, 560.0);
  std::normal_distribution<double> px(0.0, nz.pixel_px);
  std::normal_distribution<double> elev(0.0, nz.elevation_mm);
  const double k = c_medium / 1540.0;
  Data d;
  double var = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = u_px(rng);
    const double v = v_px(rng);
    const Eigen::Vector3d q(t.sx * u, t.sy * v * k, elev(rng));  // true tip in the image [mm]
    Iso3 pose = t.ref_marker;
    if (moving) pose = pose * make_iso(exp_so3(iso_noise(rng, 0.5)), iso_noise(rng, 40.0));
    const Eigen::Vector3d q_marker = t.marker_image * q;
    const Eigen::Vector3d tip = pose * q_marker;
    Iso3 measured = pose;
    measured.linear() = exp_so3(iso_noise(rng, nz.marker_deg * kDeg)) * pose.linear();
    measured.translation() += iso_noise(rng, nz.marker_mm);
    d.tip_ref.push_back(tip + iso_noise(rng, nz.tip_mm));
    d.ref_marker.push_back(measured);
    d.pixels.emplace_back(u + px(rng), v + px(rng));
    // E|w x q|^2 = 2 (sigma^2/3) |q|^2 for an isotropic rotation error of RMS angle sigma.
    const double rot = nz.marker_deg * kDeg;
    var += nz.tip_mm * nz.tip_mm + nz.marker_mm * nz.marker_mm +
           2.0 / 3.0 * rot * rot * q_marker.squaredNorm() + std::pow(nz.pixel_px * t.sx, 2) +
           std::pow(nz.pixel_px * t.sy * k, 2) + nz.elevation_mm * nz.elevation_mm;
  }
  d.theory_var_mm2 = var / static_cast<double>(n);
  return d;
}

UsPointerResult run(const Data& d, const UsPointerOptions& o = {}) {
  return calibrate_us_pointer(d.tip_ref, d.ref_marker, d.pixels, o);
}

double rot_err_deg(const Truth& t, const UsPointerResult& r) {
  return rotation_distance(t.marker_image.linear(), r.marker_image.linear()) / kDeg;
}
double trans_err_mm(const Truth& t, const UsPointerResult& r) {
  return (t.marker_image.translation() - r.marker_image.translation()).norm();
}

TEST(UsPointer, NoiseFreeRecoversTruthExactly) {
  const Truth t = make_truth();
  const std::uint64_t seed = 11;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const Noise none{0, 0, 0, 0, 0};
  for (bool moving : {false, true}) {
    const Data d = make_data(t, none, 60, 1540.0, rng, moving);
    const UsPointerResult r = run(d);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_LT(r.rms_mm, 1e-6);
    EXPECT_LT(rot_err_deg(t, r), 1e-6);
    EXPECT_LT(trans_err_mm(t, r), 1e-6);
    EXPECT_NEAR(r.sx_mm_px, t.sx, 1e-9);
    EXPECT_NEAR(r.sy_mm_px, t.sy, 1e-9);
    EXPECT_EQ(r.points, 60U);
  }
}

// >= 100 seeded trials at the report's noise: reprojection RMS against the noise model's
// prediction sqrt(mean sigma_i^2 (3n - p) / 3n), and the calibration error against the truth.
TEST(UsPointer, HundredTrialsAtReportNoise) {
  const Truth t = make_truth();
  const std::uint64_t seed = 20261213;
  std::printf("seed %llu, 100 trials x 60 points\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const int trials = 100;
  const std::size_t n = 60;
  double sum_rms = 0.0;
  double sum_theory = 0.0;
  double ss_rot = 0.0;
  double ss_trans = 0.0;
  double ss_sx = 0.0;
  double ss_sy = 0.0;
  double sum_sd_rot = 0.0;
  double sum_sd_trans = 0.0;
  double max_rot = 0.0;
  double max_trans = 0.0;
  double max_scale = 0.0;
  for (int k = 0; k < trials; ++k) {
    const Data d = make_data(t, Noise{}, n, 1540.0, rng);
    const UsPointerResult r = run(d);
    ASSERT_TRUE(r.ok) << r.error;
    sum_rms += r.rms_mm;
    sum_theory += std::sqrt(d.theory_var_mm2 * (3.0 * n - 8.0) / (3.0 * n));
    const double er = rot_err_deg(t, r);
    const double et = trans_err_mm(t, r);
    const double ex = 100.0 * (r.sx_mm_px / t.sx - 1.0);
    const double ey = 100.0 * (r.sy_mm_px / t.sy - 1.0);
    ss_rot += er * er;
    ss_trans += et * et;
    ss_sx += ex * ex;
    ss_sy += ey * ey;
    sum_sd_rot += r.rotation_sd_deg;
    sum_sd_trans += r.translation_sd_mm;
    max_rot = std::max(max_rot, er);
    max_trans = std::max(max_trans, et);
    max_scale = std::max({max_scale, std::abs(ex), std::abs(ey)});
  }
  const double mean_rms = sum_rms / trials;
  const double theory = sum_theory / trials;
  const double rms_rot = std::sqrt(ss_rot / trials);
  const double rms_trans = std::sqrt(ss_trans / trials);
  const double sd_rot = sum_sd_rot / trials;
  const double sd_trans = sum_sd_trans / trials;
  std::printf("%-34s %10s %10s %8s\n", "quantity", "measured", "theory", "ratio");
  std::printf("%-34s %10.3f %10.3f %8.3f\n", "mean RMS reprojection [mm]", mean_rms, theory,
              mean_rms / theory);
  std::printf("%-34s %10.3f %10.3f %8.3f\n", "RMS rotation error [deg] / fit SD", rms_rot, sd_rot,
              rms_rot / sd_rot);
  std::printf("%-34s %10.3f %10.3f %8.3f\n", "RMS origin error [mm] / fit SD", rms_trans, sd_trans,
              rms_trans / sd_trans);
  std::printf("%-34s %10.3f\n", "RMS sx error [%]", std::sqrt(ss_sx / trials));
  std::printf("%-34s %10.3f\n", "RMS sy error [%]", std::sqrt(ss_sy / trials));
  std::printf("max: rotation %.3f deg, origin %.3f mm, scale %.3f %%\n", max_rot, max_trans,
              max_scale);
  EXPECT_LE(mean_rms, 1.0);
  EXPECT_NEAR(mean_rms / theory, 1.0, 0.1);
  // The fit's own covariance predicts the real error (noise is not isotropic: loose bounds).
  EXPECT_NEAR(rms_rot / sd_rot, 1.0, 0.4);
  EXPECT_NEAR(rms_trans / sd_trans, 1.0, 0.4);
  EXPECT_LT(max_rot, 1.0);
  EXPECT_LT(max_trans, 2.0);
  EXPECT_LT(max_scale, 2.0);
}

// Data in a 1480 m/s medium: the right c_medium recovers the scanner's pixel spacing; 1540 m/s
// (no compensation) biases the axial spacing by 1480/1540 - 1 = -3.9 %. With the inverse
// factor the report writes (R = 1540/c) the "compensated" run would be off by -7.6 % instead.
TEST(UsPointer, SpeedOfSoundCompensation) {
  const Truth t = make_truth();
  const std::uint64_t seed = 1480;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const Data d = make_data(t, Noise{}, 60, 1480.0, rng);
  UsPointerOptions water;
  water.c_medium_m_s = 1480.0;
  const UsPointerResult good = run(d, water);
  const UsPointerResult bad = run(d, UsPointerOptions{});
  ASSERT_TRUE(good.ok) << good.error;
  ASSERT_TRUE(bad.ok) << bad.error;
  const double ey_good = good.sy_mm_px / t.sy - 1.0;
  const double ey_bad = bad.sy_mm_px / t.sy - 1.0;
  std::printf("sy error: c=1480 %+.2f %%, c=1540 %+.2f %% (expected %+.2f %%); sx %+.2f %%\n",
              100 * ey_good, 100 * ey_bad, 100 * (1480.0 / 1540.0 - 1.0),
              100 * (bad.sx_mm_px / t.sx - 1.0));
  EXPECT_NEAR(ey_good, 0.0, 0.005);
  EXPECT_NEAR(ey_bad, 1480.0 / 1540.0 - 1.0, 0.005);
  EXPECT_NEAR(bad.sx_mm_px / t.sx, 1.0, 0.005);  // lateral is not a time of flight
  EXPECT_DOUBLE_EQ(good.axial_factor, 1480.0 / 1540.0);

  // Known pixel spacing: the wrong speed can no longer hide in sy and shows in the residual.
  UsPointerOptions fixed = water;
  fixed.fix_scale = true;
  fixed.sx_mm_px = t.sx;
  fixed.sy_mm_px = t.sy;
  const UsPointerResult fixed_good = run(d, fixed);
  fixed.c_medium_m_s = 1540.0;
  const UsPointerResult fixed_bad = run(d, fixed);
  ASSERT_TRUE(fixed_good.ok && fixed_bad.ok);
  std::printf("fixed scale: RMS c=1480 %.3f mm, c=1540 %.3f mm\n", fixed_good.rms_mm,
              fixed_bad.rms_mm);
  EXPECT_LT(fixed_good.rms_mm, 1.0);
  EXPECT_GT(fixed_bad.rms_mm, 1.3 * fixed_good.rms_mm);
  EXPECT_LT(rot_err_deg(t, fixed_good), 0.5);
}

TEST(UsPointer, FixedScaleAndVolume) {
  const Truth t = make_truth();
  const std::uint64_t seed = 77;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const Data d = make_data(t, Noise{}, 60, 1540.0, rng);
  UsPointerOptions o;
  o.fix_scale = true;
  o.sx_mm_px = t.sx;
  o.sy_mm_px = t.sy;
  const UsPointerResult r = run(d, o);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_DOUBLE_EQ(r.sx_mm_px, t.sx);
  EXPECT_LT(rot_err_deg(t, r), 0.5);
  EXPECT_LT(trans_err_mm(t, r), 1.5);

  // 3D volume: voxel (u, v, w) with 0.3 mm elevation spacing, noise-free.
  std::uniform_real_distribution<double> uvw(-150.0, 150.0);
  std::vector<Eigen::Vector3d> tips;
  std::vector<Iso3> poses;
  std::vector<Eigen::Vector3d> voxels;
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d vox(uvw(rng), uvw(rng) + 300.0, uvw(rng) / 5.0);
    const Eigen::Vector3d q(t.sx * vox(0), t.sy * vox(1), 0.3 * vox(2));
    tips.push_back(t.ref_marker * (t.marker_image * q));
    poses.push_back(t.ref_marker);
    voxels.push_back(vox);
  }
  const UsPointerResult v = calibrate_us_pointer_volume(tips, poses, voxels, UsPointerOptions{});
  ASSERT_TRUE(v.ok) << v.error;
  EXPECT_NEAR(v.sz_mm_px, 0.3, 1e-8);
  EXPECT_LT(rot_err_deg(t, v), 1e-6);
  EXPECT_LT(v.rms_mm, 1e-6);
}

TEST(UsPointer, OutliersAreDropped) {
  const Truth t = make_truth();
  const std::uint64_t seed = 5150;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  Data d = make_data(t, Noise{}, 60, 1540.0, rng);
  const std::vector<std::size_t> bad = {3, 17, 29, 44, 58};
  for (std::size_t i : bad) d.tip_ref[i] += Eigen::Vector3d(15.0, -10.0, 8.0);
  const UsPointerResult plain = run(d);
  UsPointerOptions o;
  o.outlier_threshold_mm = 3.0;
  const UsPointerResult robust = run(d, o);
  ASSERT_TRUE(plain.ok && robust.ok) << robust.error;
  std::printf("RMS without rejection %.2f mm, with %.2f mm (%zu kept)\n", plain.rms_mm,
              robust.rms_mm, robust.points);
  EXPECT_EQ(robust.outliers, bad);
  EXPECT_EQ(robust.points, 55U);
  EXPECT_LT(robust.rms_mm, 1.0);
  EXPECT_GT(plain.rms_mm, 2.0);
  EXPECT_LT(rot_err_deg(t, robust), 0.5);
  EXPECT_EQ(robust.residuals_mm.size(), 60U);
  EXPECT_GT(robust.residuals_mm[3], 10.0);
}

// §3.5.3's evaluation: a cross-wire target imaged from 7 probe poses, its reconstructions'
// spread (precision) and their centroid's distance from the pointer's reading (accuracy).
TEST(UsPointer, EvaluationPrecisionAndAccuracy) {
  const Truth t = make_truth();
  const std::uint64_t seed = 2727;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::mt19937_64 rng(seed);
  const Data d = make_data(t, Noise{}, 60, 1540.0, rng);
  const UsPointerResult cal = run(d);
  ASSERT_TRUE(cal.ok) << cal.error;
  const Eigen::Vector3d target(37.4, 86.5, 479.2);
  std::uniform_real_distribution<double> u_px(-150.0, 150.0);
  std::uniform_real_distribution<double> v_px(100.0, 500.0);
  std::normal_distribution<double> px(0.0, 0.75);
  std::vector<Iso3> poses;
  std::vector<Eigen::Vector3d> pixels;
  for (int i = 0; i < 7; ++i) {
    const Eigen::Vector3d pix(u_px(rng), v_px(rng), 0.0);
    const Eigen::Matrix3d r = exp_so3(iso_noise(rng, 0.6)) * t.ref_marker.linear();
    const Eigen::Vector3d in_marker =
        t.marker_image * Eigen::Vector3d(t.sx * pix(0), t.sy * pix(1), 0);
    poses.push_back(make_iso(r, target - r * in_marker));
    pixels.emplace_back(pix(0) + px(rng), pix(1) + px(rng), 0.0);
  }
  const UsPointerAccuracy a = evaluate_us_calibration(cal, poses, pixels, target);
  ASSERT_TRUE(a.ok) << a.error;
  std::printf(
      "precision sd [%.3f %.3f %.3f] mm, RMS %.3f mm; accuracy [%.3f %.3f %.3f] = %.3f mm\n",
      a.sd_axes_mm(0), a.sd_axes_mm(1), a.sd_axes_mm(2), a.precision_rms_mm, a.mean_error_mm(0),
      a.mean_error_mm(1), a.mean_error_mm(2), a.accuracy_mm);
  EXPECT_EQ(a.points_ref_mm.size(), 7U);
  EXPECT_LT(a.precision_rms_mm, 1.5);
  EXPECT_LT(a.accuracy_mm, 1.5);
  EXPECT_GE(a.accuracy_rms_mm, a.accuracy_mm);

  // A calibration 3 mm off along the image's lateral axis moves every reconstruction by 3 mm
  // in a pose-dependent direction: the spread grows and the centroid misses the target.
  UsPointerResult off = cal;
  off.marker_image.translation() += off.marker_image.linear() * Eigen::Vector3d(3.0, 0.0, 0.0);
  const UsPointerAccuracy b = evaluate_us_calibration(off, poses, pixels, target);
  ASSERT_TRUE(b.ok);
  std::printf("3 mm off: accuracy RMS %.3f mm\n", b.accuracy_rms_mm);
  EXPECT_NEAR(b.accuracy_rms_mm, 3.0, 1.0);

  const UsPointerAccuracy no_truth = evaluate_us_calibration(cal, poses, pixels, std::nullopt);
  ASSERT_TRUE(no_truth.ok);
  EXPECT_FALSE(no_truth.has_truth);
}

TEST(UsPointer, DegenerateInputIsRefused) {
  const Truth t = make_truth();
  std::mt19937_64 rng(99);
  std::printf("seed 99\n");
  const Data d = make_data(t, Noise{}, 20, 1540.0, rng);
  auto expect_error = [](const UsPointerResult& r, const char* word) {
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find(word), std::string::npos) << r.error;
    std::printf("  refused: %s\n", r.error.c_str());
  };
  {
    Data e = d;
    e.tip_ref.resize(3);
    e.ref_marker.resize(3);
    e.pixels.resize(3);
    expect_error(run(e), "too few");
  }
  {
    Data e = d;
    e.pixels.pop_back();
    expect_error(run(e), "differ in number");
  }
  {
    Data e = d;  // pixels on one line (the pointer entered along a single ray)
    for (std::size_t i = 0; i < e.pixels.size(); ++i)
      e.pixels[i] = Eigen::Vector2d(10.0 + 5.0 * static_cast<double>(i),
                                    100.0 + 8.0 * static_cast<double>(i));
    expect_error(run(e), "line");
  }
  {
    Data e = d;  // the tip never moved in the image
    for (auto& p : e.pixels) p = Eigen::Vector2d(12.0, 300.0);
    expect_error(run(e), "barely move");
  }
  {
    Data e = d;
    e.tip_ref[4](1) = std::nan("");
    expect_error(run(e), "non-finite");
  }
  {
    Data e = d;
    e.ref_marker[2].matrix()(0, 3) = INFINITY;
    expect_error(run(e), "non-finite");
  }
  {
    Data e = d;
    e.ref_marker[2].linear() *= 1.1;
    expect_error(run(e), "rigid");
  }
  UsPointerOptions o;
  o.fix_scale = true;
  expect_error(run(d, o), "fix_scale");
  o = UsPointerOptions{};
  o.c_medium_m_s = 0.0;
  expect_error(run(d, o), "speeds of sound");

  // A probe that never moves is the report's own protocol, not a degenerate case.
  const UsPointerResult fixed_probe = run(d);
  EXPECT_TRUE(fixed_probe.ok) << fixed_probe.error;

  UsPointerResult invalid;
  invalid.error = "x";
  const std::vector<Iso3> poses(3, t.ref_marker);
  const std::vector<Eigen::Vector3d> pix(3, Eigen::Vector3d(1, 2, 0));
  EXPECT_FALSE(evaluate_us_calibration(invalid, poses, pix, std::nullopt).ok);
  EXPECT_FALSE(
      evaluate_us_calibration(fixed_probe, poses, std::span(pix).first(2), std::nullopt).ok);
  EXPECT_FALSE(evaluate_us_calibration(fixed_probe, std::span(poses).first(1),
                                       std::span(pix).first(1), std::nullopt)
                   .ok);
}

}  // namespace
