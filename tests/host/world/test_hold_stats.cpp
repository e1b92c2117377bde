#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "world/experiments.hpp"
#include "world/world_geometry.hpp"

namespace sonoservo::world {
namespace {

// Steady-state statistics in the paper's axes: a known offset and a known alternating spread.
TEST(HoldStats, MeanErrorAndStandardDeviationInThePapersAxes) {
  const int d = 1;
  const Eigen::Vector3d target_p{48, 50, 100};
  std::vector<Sample> log;
  for (int i = 0; i < 100; ++i) {
    Sample s;
    s.t_s = 0.04 * i;
    const double wobble = (i % 2 == 0) ? 0.3 : -0.3;  // σ = 0.3·sqrt(n/(n−1)) in z
    s.true_tip_image = image_point_from_paper(target_p + Eigen::Vector3d(0.2, 0.0, wobble), d);
    s.target_image = image_point_from_paper(target_p, d);
    s.tracked = i < 50;
    s.tracked_tip_image = s.true_tip_image;
    log.push_back(s);
  }
  const HoldStats h = hold_stats(log, 0.0, 4.0, d);
  EXPECT_EQ(h.samples, 100U);
  EXPECT_EQ(h.tracked, 50U);
  EXPECT_NEAR(h.mean_error_paper.x(), 0.2, 1e-9);
  EXPECT_NEAR(h.mean_error_paper.z(), 0.0, 1e-9);
  EXPECT_NEAR(h.sd_paper.x(), 0.0, 1e-9);
  EXPECT_NEAR(h.sd_paper.z(), 0.3 * std::sqrt(100.0 / 99.0), 1e-9);
  EXPECT_NEAR(h.mean_abs_error_mm, std::sqrt(0.04 + 0.09), 1e-9);
  // A window that holds nothing gives nothing.
  EXPECT_EQ(hold_stats(log, 10.0, 11.0, d).samples, 0U);
}

// Fig. 9's figures of a synthetic traverse along x from 0 to 10 mm: a ramp at 2 mm/s with a
// 0.3 mm side step, 0.5 mm past the target at its peak, resting 0.2 mm past it.
TEST(TraverseStats, OvershootRiseSettlingAndDeviation) {
  const Eigen::Vector3d from(0, 0, 0);
  const Eigen::Vector3d to(10, 0, 0);
  std::vector<Sample> log;
  for (int i = 0; i <= 1000; ++i) {
    Sample s;
    s.t_s = 1.0 + 0.01 * i;  // the traverse was commanded at t = 1 s
    const double t = 0.01 * i;
    double x = std::min(10.0, 2.0 * t);
    if (t > 5.0 && t < 6.0) x = 10.0 + 0.5 * (t - 5.0);  // out to 10.5
    if (t >= 6.0) x = 10.2;
    s.true_tip_image = Eigen::Vector3d(x, t > 2.0 && t < 3.0 ? 0.3 : 0.0, 0.0);
    s.true_error_mm = (s.true_tip_image - to).norm();
    log.push_back(s);
  }
  const Traverse tr = traverse_stats(log, 1.0, from, to);
  EXPECT_NEAR(tr.overshoot_mm, 0.5, 0.01);
  EXPECT_NEAR(tr.overshoot_past_rest_mm, 0.3, 0.01);
  EXPECT_NEAR(tr.rise_s, 4.5, 0.011);      // 9 mm at 2 mm/s
  EXPECT_NEAR(tr.settling_s, 4.5, 0.011);  // within 1 mm for good from x = 9 mm
  EXPECT_NEAR(tr.max_lateral_mm, 0.3, 1e-9);
  EXPECT_NEAR(tr.final_error_mm, 0.2, 1e-9);
  EXPECT_EQ(tr.log.size(), log.size());
  EXPECT_EQ(traverse_stats({}, 0.0, from, to).log.size(), 0U);
}

TEST(HoldStats, TableOneHasThePapersFiveLocations) {
  const auto locs = table1_locations();
  ASSERT_EQ(locs.size(), 5U);
  EXPECT_EQ(locs[4], Eigen::Vector3d(48, 50, 50));
}

}  // namespace
}  // namespace sonoservo::world
