// The detection pipeline on synthetic volumes (sim_us), fixed seeds, and on real PLUS volumes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "detect/detector.hpp"
#include "detect_test_util.hpp"
#include "volume/volume_io.hpp"

namespace sonoservo::detect {
namespace {

using test::Placement;

struct Tally {
  int total = 0, ok = 0;
  double se_theta = 0, se_tip = 0, se_t = 0, max_axis = 0, max_tip = 0, max_theta = 0;
  void add(const Detection& d, const sim_us::GroundTruth& t) {
    ++total;
    if (!d.ok()) return;
    ++ok;
    const double th = test::theta_error_deg(d.marker.theta_rad, t);
    const double tip = (d.pose.tip_mm - t.tip_mm).norm();
    se_theta += th * th;
    se_tip += tip * tip;
    se_t += (d.marker.t_mm - t.t_mm) * (d.marker.t_mm - t.t_mm);
    max_axis = std::max(max_axis, test::axis_error_deg(d, t));
    max_tip = std::max(max_tip, tip);
    max_theta = std::max(max_theta, std::abs(th));
  }
  double rms(double se) const { return ok > 0 ? std::sqrt(se / ok) : 0.0; }
  void print(const char* what) const {
    std::printf(
        "%s: %d/%d ok, theta RMS %.2f deg (max %.2f), tip RMS %.2f mm (max %.2f), "
        "t RMS %.2f mm, axis max %.3f deg\n",
        what, ok, total, rms(se_theta), max_theta, rms(se_tip), max_tip, rms(se_t), max_axis);
  }
};

// The paper's rotation experiment (§IV: x = 48, y = 50, z = 85 mm, image z = depth), over the
// full turn instead of its 40-200°.
Tally full_turn(double noise, int steps, std::uint64_t seed0, ShaftMethod method) {
  volume::Volume vol;
  DetectorOptions opt;
  opt.depth_axis = 2;
  opt.shaft_method = method;
  Detector det(opt);
  Tally tally;
  for (int k = 0; k < steps; ++k) {
    const Placement p{Eigen::Vector3d(48, 50, 85), 25.0, 180.0, 360.0 * k / steps + 3.0};
    const sim_us::GroundTruth t =
        test::render(p, seed0 + static_cast<std::uint64_t>(k), noise, 2, vol);
    const Detection& d = det.detect(vol);
    if (std::getenv("VERBOSE") != nullptr) {
      std::printf(
          "  k %d %s sheet %.2f rms %.2f step %.2f ridges %d contrast %.2f res %.2f amb %.2f conf "
          "%.2f theta err %.1f\n",
          k, std::string(to_string(d.status)).c_str(), d.sheet_fraction, d.surface_rms_mm,
          d.marker_step_mm, d.ridges_found, d.ridge_contrast, d.marker.residual_mm,
          d.marker.ambiguity, d.pose.confidence, test::theta_error_deg(d.marker.theta_rad, t));
    }
    tally.add(d, t);
  }
  return tally;
}

TEST(Detector, NoiseFreeFullTurn) {
  const Tally t = full_turn(0.0, 24, 100, ShaftMethod::kRobust);
  t.print("noise-free, 24 rotations, seed 100");
  EXPECT_GE(t.ok, 22);
  EXPECT_LT(t.max_axis, 0.3);
  EXPECT_LT(t.rms(t.se_theta), 3.0);
  EXPECT_LT(t.max_theta, 8.0);
  EXPECT_LT(t.max_tip, 0.8);
}

TEST(Detector, SpeckleFullTurn) {
  const Tally t = full_turn(1.0, 24, 200, ShaftMethod::kRobust);
  t.print("noise 1, 24 rotations, seed 200");
  EXPECT_GE(t.ok, 20);
  EXPECT_LT(t.max_axis, 0.5);
  EXPECT_LT(t.rms(t.se_theta), 4.0);  // unfiltered; the filter brings it under 3 (accuracy table)
  EXPECT_LT(t.max_theta, 15.0);       // no gross error
  EXPECT_LT(t.rms(t.se_tip), 0.5);
  EXPECT_LT(t.max_tip, 1.5);
}

TEST(Detector, PaperBaselineAxisIsWorse) {
  // The paper's threshold + SVD line on the same volumes: scatterers and the reverberation pull
  // the axis; the robust line does not move.
  volume::Volume vol;
  DetectorOptions opt;
  opt.depth_axis = 2;
  Detector robust(opt);
  opt.shaft_method = ShaftMethod::kPaperSvd;
  Detector paper(opt);
  double worst_robust = 0.0;
  double worst_paper = 0.0;
  for (int k = 0; k < 4; ++k) {
    const Placement p{Eigen::Vector3d(48, 50, 100), 30.0, 180.0, 90.0 * k};
    const sim_us::GroundTruth t = test::render(p, 300 + static_cast<std::uint64_t>(k), 1.0, 2, vol);
    const Detection& r = robust.detect(vol);
    ASSERT_TRUE(r.frame.ok());
    worst_robust = std::max(worst_robust, test::axis_error_deg(r, t));
    const Detection& q = paper.detect(vol);
    if (q.frame.ok())
      worst_paper = std::max(worst_paper, test::axis_error_deg(q, t));
    else
      worst_paper = 90.0;
  }
  std::printf("axis error, worst of 4: robust %.3f deg, paper SVD %.3f deg\n", worst_robust,
              worst_paper);
  EXPECT_LT(worst_robust, 0.5);
  EXPECT_GT(worst_paper, worst_robust);
}

TEST(Detector, DepthAlongY) {
  // The sim's default orientation (PLUS MFA: y is depth).
  volume::Volume vol;
  Detector det;  // depth_axis 1
  const Placement p{Eigen::Vector3d(60, 90, 80), 25.0, 0.0, 120.0};
  const sim_us::GroundTruth t = test::render(p, 11, 1.0, 1, vol);
  const Detection& d = det.detect(vol);
  ASSERT_TRUE(d.ok()) << to_string(d.status);
  EXPECT_LT(test::axis_error_deg(d, t), 0.5);
  EXPECT_LT(std::abs(test::theta_error_deg(d.marker.theta_rad, t)), 10.0);
  EXPECT_LT((d.pose.tip_mm - t.tip_mm).norm(), 1.0);
  EXPECT_GT(d.pose.confidence, 0.0);
}

TEST(Detector, SameVolumeSameAnswerWhateverCameBefore) {
  // No state leaks from one volume into the next (scratch buffers, bitmaps).
  volume::Volume a, b;
  test::render({Eigen::Vector3d(48, 50, 85), 25.0, 180.0, 70.0}, 21, 1.0, 2, a);
  test::render({Eigen::Vector3d(60, 40, 110), 35.0, 150.0, 250.0}, 22, 1.0, 2, b);
  DetectorOptions opt;
  opt.depth_axis = 2;
  Detector det(opt);
  const Detection first = det.detect(a);
  (void)det.detect(b);
  const Detection again = det.detect(a);
  EXPECT_EQ(first.status, again.status);
  EXPECT_EQ(first.candidate_count, again.candidate_count);
  EXPECT_EQ(first.connected_count, again.connected_count);
  EXPECT_EQ(first.marker.theta_rad, again.marker.theta_rad);
  EXPECT_TRUE(first.pose.T_i_m.isApprox(again.pose.T_i_m, 0.0) ||
              first.pose.T_i_m.matrix() == again.pose.T_i_m.matrix());
}

TEST(Detector, SpeckleOnlyIsNotAnInstrument) {
  const std::uint64_t seed = 77;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  volume::Volume vol;
  volume::VolumeGeometry g;
  g.dims = {120, 120, 130};
  g.spacing_mm = Eigen::Vector3d::Constant(0.9);
  vol.reset(g, volume::ElementType::kU8);
  std::mt19937_64 rng(seed);
  auto* p = reinterpret_cast<std::uint8_t*>(vol.voxels.data());
  for (std::size_t i = 0; i < g.voxel_count(); ++i) {
    p[i] = static_cast<std::uint8_t>(20 + rng() % 60U);
  }
  Detector det;
  const Detection& d = det.detect(vol);
  EXPECT_FALSE(d.ok());
  EXPECT_NE(d.status, DetectStatus::kBadVolume);
}

TEST(Detector, SaturatedTinyAndAnisotropicVolumesAreRefusedCleanly) {
  Detector det;
  volume::Volume vol;
  volume::VolumeGeometry g;
  g.dims = {64, 64, 64};
  g.spacing_mm = Eigen::Vector3d(0.3, 1.7, 0.9);
  vol.reset(g, volume::ElementType::kU8);
  std::fill_n(reinterpret_cast<std::uint8_t*>(vol.voxels.data()), g.voxel_count(), 255);
  Detection d = det.detect(vol);  // all saturated: a sheet, never a pose
  EXPECT_FALSE(d.ok()) << to_string(d.status);
  EXPECT_NE(d.status, DetectStatus::kBadVolume);
  g.dims = {2, 2, 2};
  vol.reset(g, volume::ElementType::kU8);
  std::fill_n(reinterpret_cast<std::uint8_t*>(vol.voxels.data()), g.voxel_count(), 200);
  d = det.detect(vol);
  EXPECT_FALSE(d.ok());
  g.dims = {300, 3, 3};  // a thin rod of a volume
  vol.reset(g, volume::ElementType::kU8);
  std::fill_n(reinterpret_cast<std::uint8_t*>(vol.voxels.data()), g.voxel_count(), 0);
  d = det.detect(vol);
  EXPECT_FALSE(d.ok());
}

TEST(Detector, RefusesUnusableVolumes) {
  Detector det;
  volume::Volume vol;
  volume::VolumeGeometry g;
  g.dims = {64, 64, 1};  // a 2-D frame
  vol.reset(g, volume::ElementType::kU8);
  EXPECT_EQ(det.detect(vol).status, DetectStatus::kBadVolume);
  g.dims = {16, 16, 16};
  vol.reset(g, volume::ElementType::kU16);
  EXPECT_EQ(det.detect(vol).status, DetectStatus::kBadVolume);
  g.spacing_mm = Eigen::Vector3d(0.9, 0.0, 0.9);
  vol.reset(g, volume::ElementType::kU8);
  EXPECT_EQ(det.detect(vol).status, DetectStatus::kBadVolume);
  volume::VolumeView empty;
  EXPECT_EQ(det.detect(empty).status, DetectStatus::kBadVolume);
  // A depth axis that is not an image axis.
  g.spacing_mm = Eigen::Vector3d::Constant(0.9);
  vol.reset(g, volume::ElementType::kU8);
  std::fill_n(reinterpret_cast<std::uint8_t*>(vol.voxels.data()), g.voxel_count(), 200);
  for (const int axis : {-1, 3, 7}) {
    DetectorOptions bad;
    bad.depth_axis = axis;
    Detector d(bad);
    EXPECT_EQ(d.detect(vol).status, DetectStatus::kBadVolume) << axis;
  }
  EXPECT_FALSE(to_string(DetectStatus::kRidgeCount).empty());
}

TEST(Detector, StageTimesWithAClock) {
  volume::Volume vol;
  const Placement p{Eigen::Vector3d(48, 50, 85), 25.0, 180.0, 40.0};
  test::render(p, 5, 1.0, 2, vol);
  static std::uint64_t fake_ns = 0;
  DetectorOptions opt;
  opt.depth_axis = 2;
  // A simulated clock: every reading advances by 1 µs.
  Detector det(opt, [] { return fake_ns += 1000; });
  const Detection& d = det.detect(vol);
  EXPECT_TRUE(d.ok());
  EXPECT_DOUBLE_EQ(d.times.candidates_us, 1.0);
  EXPECT_DOUBLE_EQ(d.times.shaft_us, 1.0);
  EXPECT_GT(d.times.total_us, d.times.marker_us);
}

const std::string kPlusDir = SONOSERVO_PLUS_DATA_DIR;

TEST(Detector, RealPlusVolumesRunCleanly) {
  if (!std::filesystem::is_directory(kPlusDir)) {
    GTEST_SKIP() << "PLUS sample data not found at " << kPlusDir;
  }
  Detector det;
  volume::Volume v;
  ASSERT_TRUE(volume::read_volume(kPlusDir + "/SpinePhantomFreehandReconstructed.mha", v));
  const Detection& d = det.detect(v);
  std::printf(
      "spine phantom (no instrument): %s, %zu candidates at >= %d, %zu first echoes, "
      "%zu on the line, surface RMS %.2f mm, marker step %.2f mm, ridges %d, "
      "residual %.2f mm, confidence %.2f, sheet %.2f\n",
      std::string(to_string(d.status)).c_str(), d.candidate_count, d.threshold, d.first_echo_count,
      d.shaft_inliers, d.surface_rms_mm, d.marker_step_mm, d.ridges_found, d.marker.residual_mm,
      d.pose.confidence, d.sheet_fraction);
  EXPECT_FALSE(d.ok());  // a spine is not an instrument with a marker
  EXPECT_NE(d.status, DetectStatus::kBadVolume);
  volume::Sequence s;
  ASSERT_TRUE(volume::read_sequence(kPlusDir + "/NwirePhantomFreehandCropped.igs.mha", s));
  for (std::size_t f = 0; f < s.frame_count(); ++f) {
    // 2-D B-mode frames: refused cleanly, never a pose.
    EXPECT_EQ(det.detect(s.frame(f)).status, DetectStatus::kBadVolume);
  }
}

}  // namespace
}  // namespace sonoservo::detect
