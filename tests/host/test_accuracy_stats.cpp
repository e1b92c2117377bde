// Statistics and scene planning of `sonoservo track accuracy` (cli/accuracy_stats.hpp,
// cli/accuracy_plan.hpp, cli/track_accuracy.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "cli/accuracy_plan.hpp"
#include "cli/accuracy_report.hpp"
#include "cli/accuracy_stats.hpp"
#include "cli/track_accuracy.hpp"

namespace sonoservo::host {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(AccuracyStats, RmsOfKnownValues) {
  EXPECT_DOUBLE_EQ(rms(std::vector<double>{}), 0.0);
  EXPECT_DOUBLE_EQ(rms(std::vector<double>{3.0, -4.0}), std::sqrt(12.5));
  EXPECT_DOUBLE_EQ(rms(std::vector<double>{-2.0, -2.0, -2.0}), 2.0);
}

TEST(AccuracyStats, PercentileInterpolatesLikeNumpy) {
  EXPECT_DOUBLE_EQ(percentile({}, 50.0), 0.0);
  EXPECT_DOUBLE_EQ(percentile({7.0}, 95.0), 7.0);
  const std::vector<double> v{4.0, 1.0, 3.0, 2.0};  // unsorted on purpose
  EXPECT_DOUBLE_EQ(percentile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile(v, 100.0), 4.0);
  EXPECT_DOUBLE_EQ(percentile(v, 50.0), 2.5);
  EXPECT_DOUBLE_EQ(percentile(v, 95.0), 3.85);  // numpy.percentile([1,2,3,4], 95)
  EXPECT_DOUBLE_EQ(percentile(v, 150.0), 4.0);  // clamped
  std::vector<double> hundred;
  for (int i = 1; i <= 101; ++i) hundred.push_back(i);
  EXPECT_DOUBLE_EQ(percentile(hundred, 95.0), 96.0);
}

TEST(AccuracyStats, GrossErrorOnAnyLimitOrNaN) {
  EXPECT_FALSE(is_gross({1.0, 1.0, 1.0, 0.0}));
  EXPECT_FALSE(is_gross({15.0, 3.0, -15.0, 0.0}));  // limits inclusive
  EXPECT_TRUE(is_gross({15.1, 0.0, 0.0, 0.0}));
  EXPECT_TRUE(is_gross({0.0, 3.1, 0.0, 0.0}));
  EXPECT_TRUE(is_gross({0.0, 0.0, -15.1, 0.0}));
  EXPECT_TRUE(is_gross({std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, 0.0}));
  EXPECT_FALSE(is_gross({0.0, 0.0, 20.0, 0.0}, {15.0, 3.0, 25.0}));
}

TEST(AccuracyStats, SummaryOfARow) {
  const std::vector<PoseError> e{
      {0.1, 0.3, 1.0, 0.2}, {0.2, 0.4, -1.0, -0.2}, {0.3, 0.0, 2.0, 0.0}, {20.0, 5.0, 3.0, 0.0}};
  const ErrorSummary s = summarize(e, 10);
  EXPECT_EQ(s.total, 10U);
  EXPECT_EQ(s.reported, 4U);
  EXPECT_EQ(s.gross, 1U);
  EXPECT_DOUBLE_EQ(s.report_rate(), 0.4);
  EXPECT_DOUBLE_EQ(s.gross_rate(), 0.25);
  EXPECT_DOUBLE_EQ(s.axis_p50_deg, 0.25);
  EXPECT_DOUBLE_EQ(s.tip_rms_mm, std::sqrt((0.09 + 0.16 + 25.0) / 4.0));
  EXPECT_DOUBLE_EQ(s.theta_rms_deg, std::sqrt(15.0 / 4.0));
  EXPECT_DOUBLE_EQ(s.t_rms_mm, std::sqrt(0.08 / 4.0));

  const ErrorSummary none = summarize({}, 5);
  EXPECT_EQ(none.reported, 0U);
  EXPECT_DOUBLE_EQ(none.report_rate(), 0.0);
  EXPECT_DOUBLE_EQ(none.gross_rate(), 0.0);
  EXPECT_DOUBLE_EQ(summarize({}, 0).report_rate(), 0.0);
}

TEST(AccuracyStats, PoseErrorUsesTheWrappedThetaDifference) {
  const Eigen::Vector3d tip(10, 20, 30);
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 0, 1).normalized();
  const PoseError same = pose_error(tip, axis, 0.01, 5.0, tip, axis, 2.0 * kPi - 0.01, 5.0);
  EXPECT_NEAR(same.axis_deg, 0.0, 1e-6);
  EXPECT_NEAR(same.tip_mm, 0.0, 1e-12);
  EXPECT_NEAR(same.theta_deg, 0.02 * 180.0 / kPi, 1e-9);
  const PoseError off =
      pose_error(tip + Eigen::Vector3d(0, 3, 4), -axis, 1.0, 4.5, tip, axis, 1.0, 5.0);
  EXPECT_NEAR(off.axis_deg, 180.0, 1e-9);  // a reversed axis is the largest axis error
  EXPECT_NEAR(off.tip_mm, 5.0, 1e-12);
  EXPECT_NEAR(off.t_mm, -0.5, 1e-12);
}

TEST(AccuracyStats, ParsesNoiseLists) {
  std::vector<double> v;
  ASSERT_TRUE(parse_noise_levels("1.0", v));
  EXPECT_EQ(v, std::vector<double>{1.0});
  ASSERT_TRUE(parse_noise_levels("0,0.5,2", v));
  EXPECT_EQ(v, (std::vector<double>{0.0, 0.5, 2.0}));
  EXPECT_FALSE(parse_noise_levels("", v));
  EXPECT_FALSE(parse_noise_levels("abc", v));
  EXPECT_FALSE(parse_noise_levels("1,", v));
  EXPECT_FALSE(parse_noise_levels("1,,2", v));
  EXPECT_FALSE(parse_noise_levels("1x", v));
  EXPECT_FALSE(parse_noise_levels("-1", v));
  EXPECT_FALSE(parse_noise_levels("11", v));
  EXPECT_FALSE(parse_noise_levels("nan", v));
}

TEST(AccuracyPlan, SegmentsFitTheImageAndCoverTheta) {
  sim_us::ImagingParams params;
  params.depth_axis = 2;
  const sim_us::InstrumentModel instrument;
  PlanOptions opt;
  opt.trials = 1000;
  opt.frames_per_segment = 25;
  const Plan plan = plan_segments(opt, params, instrument);
  ASSERT_TRUE(plan.ok()) << plan.problem;
  ASSERT_EQ(plan.segments.size(), 40U);
  ASSERT_GE(plan.locations.size(), 6U + 27U);
  EXPECT_EQ(plan.locations[0].tip_mm, Eigen::Vector3d(28, 50, 100));
  EXPECT_EQ(plan.locations[5].tip_mm, Eigen::Vector3d(48, 50, 85));
  const tracking::ImageBox box = params.box();
  std::vector<int> theta_bins(12, 0);
  std::size_t volumes = 0;
  for (const SegmentPlan& s : plan.segments) {
    EXPECT_EQ(s.first_volume, volumes);
    volumes += s.frames;
    EXPECT_GE(s.pitch_rad, 15.0 * kPi / 180.0 - 1e-12);
    EXPECT_LE(s.pitch_rad, 45.0 * kPi / 180.0 + 1e-12);
    EXPECT_LE(s.step_mm.norm(), opt.max_step_mm + 1e-12);
    for (std::size_t k = 0; k < s.frames; ++k) {
      const FramePose p = frame_pose(s, k, params.depth_axis);
      EXPECT_TRUE(pose_fits(p.tip_mm, p.axis, box, instrument, opt.margin_mm));
      const sim_us::PoseResult pr =
          sim_us::pose_from_tip(p.tip_mm, p.axis, p.theta_rad, box, instrument);
      const sim_us::GroundTruth g = sim_us::ground_truth(pr.T_i_m, box, instrument);
      EXPECT_TRUE(g.ok() && g.tip_in_image && g.marker_in_image) << "segment " << s.index;
      ++theta_bins[std::min(11, static_cast<int>(p.theta_rad / (kPi / 6.0)))];
    }
  }
  EXPECT_EQ(volumes, opt.trials);
  for (int n : theta_bins) {  // 1000 / 12 ≈ 83 per 30° bin
    EXPECT_GT(n, 50);
    EXPECT_LT(n, 120);
  }
  // Deterministic in the seed.
  const Plan again = plan_segments(opt, params, instrument);
  EXPECT_EQ(again.segments[7].yaw_rad, plan.segments[7].yaw_rad);
}

}  // namespace
}  // namespace sonoservo::host
