#include "detect_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "tracking/marker_pose.hpp"

namespace sonoservo::detect::test {

constexpr double kDeg = std::numbers::pi / 180.0;

sim_us::GroundTruth render(const Placement& p, std::uint64_t seed, double noise, int depth_axis,
                           volume::Volume& vol) {
  sim_us::ImagingParams img;
  img.depth_axis = depth_axis;
  img.scale_noise(noise);
  sim_us::Scene scene;
  const Eigen::Vector3d axis =
      sim_us::axis_from_angles(p.pitch_deg * kDeg, p.yaw_deg * kDeg, depth_axis);
  scene.T_i_m =
      sim_us::pose_from_tip(p.tip_mm, axis, p.theta_deg * kDeg, img.box(), scene.instrument).T_i_m;
  const sim_us::GenerateResult r = sim_us::generate(scene, img, seed, vol);
  EXPECT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.truth.marker_in_image);
  return r.truth;
}

double axis_error_deg(const Detection& d, const sim_us::GroundTruth& t) {
  const double c = std::abs(d.frame.z_axis().dot(t.axis));
  return std::acos(std::min(1.0, c)) / kDeg;
}

double theta_error_deg(double theta_rad, const sim_us::GroundTruth& t) {
  return tracking::angle_difference_rad(theta_rad, t.theta_rad) / kDeg;
}

}  // namespace sonoservo::detect::test
