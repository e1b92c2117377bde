// Mock-probe calibration by three touched points (seed 001 §3.5.4; docs/calibration.md): a
// tracked pointer touches the probe tip centre (origin), a point on the probe's +x axis and a
// point on its +y side; the three positions (in the tracker / camera frame, mm) define the probe
// frame.
//
// Definition used here (right-handed, orthonormal):
//   x = normalise(on_x - origin)
//   z = normalise(x × (on_y - origin))
//   y = z × x
//   frame_ref = [x y z | origin] = T_ref_probe (probe-frame points into the points' frame).
// The seed's formula differs: it takes the axes as (origin - X)/|origin - X| and
// (origin - Y)/|origin - Y| (pointing from the touched points to the origin), the third column
// as a cross product of the raw positions, and states that the resulting frame is left-handed
// and not orthonormalised. This function instead returns a proper rotation so that it composes
// with the rest of the frame graph; the measured non-perpendicularity is reported.
// Pure: Eigen only; errors come back in the result, nothing throws.
#pragma once

#include <string>

#include "calib/rigid.hpp"

namespace sonoservo::host::calib {

/// Tuning for three_point_frame().
struct ThreePointOptions {
  double min_length_mm = 1.0;   ///< on_x and on_y must lie at least this far from origin
  double min_angle_deg = 10.0;  ///< angle between the two arms must be in [this, 180 - this]
};

/// The probe frame from three points. On ok == false only `error` is meaningful.
struct ThreePointFrame {
  bool ok = false;
  std::string error;
  Iso3 frame_ref = Iso3::Identity();     ///< T_ref_probe
  double orthogonality_error_deg = 0.0;  ///< |90 deg - angle(on_x - origin, on_y - origin)|
  double x_length_mm = 0.0;              ///< |on_x - origin| [mm]
  double y_length_mm = 0.0;              ///< |on_y - origin| [mm]
};

/// The probe frame of three touched points (all in the same reference frame, mm).
ThreePointFrame three_point_frame(const Eigen::Vector3d& origin, const Eigen::Vector3d& on_x,
                                  const Eigen::Vector3d& on_y,
                                  const ThreePointOptions& options = {});

}  // namespace sonoservo::host::calib
