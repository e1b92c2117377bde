// The vertical slice through the shaft and the surface contour in it (docs/detection.md,
// "Slice and contour"; paper §III.A).
//
// A SliceFrame is an orthonormal frame on the current estimate of the shaft axis: z along the
// axis towards the tip, y in the vertical plane through it towards the scan head, x = y × z. The
// slice is the plane x = 0; it is sampled at `step_mm` (2× the voxel rate: the paper's
// "super-sampled by a factor of 2 using linear interpolation") along z (u) and y (v), averaging
// three slice-parallel planes (x = −step, 0, +step; weights ¼, ½, ¼) against speckle. For every
// column u the surface is the brightest sample in v ∈ [v_min, v_max] (the echo of the surface
// facing the transducer), refined to sub-sample by a parabola: h(u) is the surface height above
// the axis estimate. The lateral centre of the column is the centroid of the background-free
// profile across x at that height (the specular echo of a cylinder is symmetric about its axis).
//
// Pure logic, no allocation once the buffers have grown.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace sonoservo::detect {

/// Trilinear interpolation in a u8 volume, in image coordinates [mm] (docs/tracking.md).
class VolumeSampler {
 public:
  VolumeSampler(const std::uint8_t* data, const std::array<std::size_t, 3>& dims,
                const Eigen::Vector3d& spacing_mm);
  /// Grey level at `p_mm`; −1 outside the box of voxel centres.
  float at(const Eigen::Vector3d& p_mm) const;

 private:
  const std::uint8_t* data_;
  std::array<std::size_t, 3> dims_;
  Eigen::Vector3d inv_spacing_;
  std::size_t stride_y_, stride_z_;
};

struct SliceFrame {
  Eigen::Vector3d origin_mm = Eigen::Vector3d::Zero();  ///< a point on the axis (u = 0)
  Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  Eigen::Vector3d y = Eigen::Vector3d::UnitY();  ///< towards the scan head, ⊥ z
  Eigen::Vector3d z = Eigen::Vector3d::UnitZ();  ///< along the axis, towards the tip
  /// The frame of an axis (point, unit direction towards the tip) given the depth direction.
  static SliceFrame on_axis(const Eigen::Vector3d& point_mm, const Eigen::Vector3d& z,
                            const Eigen::Vector3d& depth_direction);
  Eigen::Vector3d point(double x_mm, double y_mm, double u_mm) const {
    return origin_mm + x_mm * x + y_mm * y + u_mm * z;
  }
};

struct StripParams {
  double step_mm = 0.45;
  double u_min_mm = 0.0;  ///< first column along z [mm]
  double u_max_mm = 0.0;  ///< last column
  double v_min_mm = 0.0;  ///< surface search range, height above the axis [mm]
  double v_max_mm = 6.0;
  double lateral_half_width_mm = 3.6;   ///< lateral profile extent either side of the slice
  float min_peak = 30.0F;               ///< weaker surface echo: no surface in the column
  double centroid_half_width_mm = 1.2;  ///< echo centre: centroid over ± this about the peak
};

/// One column of the strip.
struct Column {
  float u_mm = 0.0F;
  float height_mm = 0.0F;   ///< surface height above the axis (valid only when `surface`)
  float peak = 0.0F;        ///< grey level of the surface echo
  float lateral_mm = 0.0F;  ///< lateral centre along x (valid only when `lateral`)
  /// Mean of the lateral profile's two ends / peak: low beside a cylinder's top, near 1 on a
  /// sheet (valid only when `lateral`).
  float edge_ratio = 1.0F;
  bool surface = false;
  bool lateral = false;
};

/// Samples the strip and fills one Column per step from u_min to u_max.
void sample_columns(const VolumeSampler& vol, const SliceFrame& frame, const StripParams& p,
                    std::vector<Column>& out, std::vector<float>& scratch);

}  // namespace sonoservo::detect
