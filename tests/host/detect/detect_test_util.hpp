// Helpers of the detection tests: scenes rendered by sim_us and error measures.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "detect/detector.hpp"
#include "sim_us/us_generator.hpp"

namespace sonoservo::detect::test {

/// An instrument placement: tip [mm], axis angles and marker rotation [deg].
struct Placement {
  Eigen::Vector3d tip_mm;
  double pitch_deg = 25.0;
  double yaw_deg = 180.0;
  double theta_deg = 0.0;
};

/// Renders the placement (noise level as ImagingParams::scale_noise) and returns the truth.
sim_us::GroundTruth render(const Placement& p, std::uint64_t seed, double noise, int depth_axis,
                           volume::Volume& vol);

/// Angle [deg] between the detected and the true axis (either sign).
double axis_error_deg(const Detection& d, const sim_us::GroundTruth& t);
/// Signed θ error [deg] in (−180, 180].
double theta_error_deg(double theta_rad, const sim_us::GroundTruth& t);

}  // namespace sonoservo::detect::test
