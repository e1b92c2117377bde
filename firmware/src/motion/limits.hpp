// Limits of Cartesian path generation [mm, s]. Each bounds the Euclidean norm of the 3-D vector
// (speed, ‖acceleration‖, ‖jerk‖), not a per-axis value; all must be finite and > 0
// (JerkLimitedPath::limits_valid).
#pragma once

namespace sonoservo::fw {

struct PathLimits {
  double v_max_mm_s = 50.0;     ///< speed along the path
  double a_max_mm_s2 = 500.0;   ///< acceleration magnitude
  double j_max_mm_s3 = 5000.0;  ///< jerk magnitude
};

}  // namespace sonoservo::fw
