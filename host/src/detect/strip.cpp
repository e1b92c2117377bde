// Slice sampling and the per-column surface and lateral centre (strip.hpp).
#include "detect/strip.hpp"

#include <algorithm>
#include <cmath>

namespace sonoservo::detect {

VolumeSampler::VolumeSampler(const std::uint8_t* data, const std::array<std::size_t, 3>& dims,
                             const Eigen::Vector3d& spacing_mm)
    : data_(data),
      dims_(dims),
      inv_spacing_(spacing_mm.cwiseInverse()),
      stride_y_(dims[0]),
      stride_z_(dims[0] * dims[1]) {}

float VolumeSampler::at(const Eigen::Vector3d& p_mm) const {
  const double fx = p_mm.x() * inv_spacing_.x();
  const double fy = p_mm.y() * inv_spacing_.y();
  const double fz = p_mm.z() * inv_spacing_.z();
  // The box of voxel centres; the last index is clamped so that index + 1 stays inside.
  if (!(fx >= 0.0 && fy >= 0.0 && fz >= 0.0)) return -1.0F;
  const double mx = static_cast<double>(dims_[0] - 1);
  const double my = static_cast<double>(dims_[1] - 1);
  const double mz = static_cast<double>(dims_[2] - 1);
  if (fx > mx || fy > my || fz > mz) return -1.0F;
  auto ix = static_cast<std::size_t>(fx);
  auto iy = static_cast<std::size_t>(fy);
  auto iz = static_cast<std::size_t>(fz);
  if (ix + 1 >= dims_[0]) ix = dims_[0] >= 2 ? dims_[0] - 2 : 0;
  if (iy + 1 >= dims_[1]) iy = dims_[1] >= 2 ? dims_[1] - 2 : 0;
  if (iz + 1 >= dims_[2]) iz = dims_[2] >= 2 ? dims_[2] - 2 : 0;
  const auto wx = static_cast<float>(fx - static_cast<double>(ix));
  const auto wy = static_cast<float>(fy - static_cast<double>(iy));
  const auto wz = static_cast<float>(fz - static_cast<double>(iz));
  const std::uint8_t* c = data_ + iz * stride_z_ + iy * stride_y_ + ix;
  const std::size_t dx = dims_[0] >= 2 ? 1 : 0;
  const std::size_t dy = dims_[1] >= 2 ? stride_y_ : 0;
  const std::size_t dz = dims_[2] >= 2 ? stride_z_ : 0;
  auto lerp = [](float a, float b, float w) { return a + (b - a) * w; };
  const float c00 = lerp(c[0], c[dx], wx);
  const float c10 = lerp(c[dy], c[dy + dx], wx);
  const float c01 = lerp(c[dz], c[dz + dx], wx);
  const float c11 = lerp(c[dz + dy], c[dz + dy + dx], wx);
  return lerp(lerp(c00, c10, wy), lerp(c01, c11, wy), wz);
}

SliceFrame SliceFrame::on_axis(const Eigen::Vector3d& point_mm, const Eigen::Vector3d& z,
                               const Eigen::Vector3d& depth_direction) {
  SliceFrame f;
  f.origin_mm = point_mm;
  f.z = z.normalized();
  Eigen::Vector3d up = -depth_direction;
  up -= up.dot(f.z) * f.z;
  f.y = up.normalized();
  f.x = f.y.cross(f.z);
  return f;
}

namespace {

/// Slab sample: three planes parallel to the slice, weights ¼, ½, ¼; −1 if any is outside.
float slab(const VolumeSampler& vol, const Eigen::Vector3d& p, const Eigen::Vector3d& dx) {
  const float a = vol.at(p - dx);
  const float b = vol.at(p);
  const float c = vol.at(p + dx);
  if (a < 0.0F || b < 0.0F || c < 0.0F) return -1.0F;
  return 0.25F * a + 0.5F * b + 0.25F * c;
}

/// Sub-sample centre of the echo around sample `best`: the centroid of the samples within
/// `half_width` samples, less their minimum. A 3-point parabola on linearly interpolated samples
/// locks to the sample grid (a ripple of ~0.1 mm along a tilted surface, enough to move a ridge);
/// the centroid of a pulse wider than about one sample is nearly shift-invariant.
double echo_centre(const float* s, std::size_t n, std::size_t best, double half_width) {
  const auto hw = static_cast<std::size_t>(std::max(1.0, std::round(half_width)));
  const std::size_t lo = best >= hw ? best - hw : 0;
  const std::size_t hi = std::min(n - 1, best + hw);
  float m = s[best];
  for (std::size_t i = lo; i <= hi; ++i) m = std::min(m, s[i]);
  double sw = 0.0;
  double si = 0.0;
  for (std::size_t i = lo; i <= hi; ++i) {
    const double w = s[i] - m;
    sw += w;
    si += w * static_cast<double>(i);
  }
  if (!(sw > 0.0)) return static_cast<double>(best);
  return si / sw;
}

}  // namespace

void sample_columns(const VolumeSampler& vol, const SliceFrame& frame, const StripParams& p,
                    std::vector<Column>& out, std::vector<float>& scratch) {
  out.clear();
  if (!(p.step_mm > 0.0) || !(p.u_max_mm >= p.u_min_mm)) return;
  const auto nu = static_cast<std::size_t>(std::floor((p.u_max_mm - p.u_min_mm) / p.step_mm)) + 1;
  const auto nv = static_cast<std::size_t>(std::floor((p.v_max_mm - p.v_min_mm) / p.step_mm)) + 1;
  const auto nl = 2 * static_cast<std::size_t>(std::floor(p.lateral_half_width_mm / p.step_mm)) + 1;
  scratch.resize(std::max(nv, nl));
  const Eigen::Vector3d dx = p.step_mm * frame.x;
  const Eigen::Vector3d dy = p.step_mm * frame.y;
  for (std::size_t iu = 0; iu < nu; ++iu) {
    Column col;
    const double u = p.u_min_mm + static_cast<double>(iu) * p.step_mm;
    col.u_mm = static_cast<float>(u);
    const Eigen::Vector3d base = frame.point(0.0, p.v_min_mm, u);
    std::size_t best = 0;
    float best_value = -1.0F;
    bool inside = true;
    for (std::size_t iv = 0; iv < nv; ++iv) {
      const float s = slab(vol, base + static_cast<double>(iv) * dy, dx);
      if (s < 0.0F) inside = false;
      scratch[iv] = s;
      if (s > best_value) {
        best_value = s;
        best = iv;
      }
    }
    // The surface must be a maximum inside the range, not at its edge, and bright enough.
    if (inside && best > 0 && best + 1 < nv && best_value >= p.min_peak) {
      col.surface = true;
      col.peak = best_value;
      col.height_mm = static_cast<float>(
          p.v_min_mm +
          echo_centre(scratch.data(), nv, best, p.centroid_half_width_mm / p.step_mm) * p.step_mm);
      // Lateral profile across x at the surface height.
      const double h = col.height_mm;
      const Eigen::Vector3d left = frame.point(-p.lateral_half_width_mm, h, u);
      float lo = 1e9F;
      bool lateral_inside = true;
      for (std::size_t il = 0; il < nl; ++il) {
        const float s = vol.at(left + static_cast<double>(il) * dx);
        if (s < 0.0F) lateral_inside = false;
        scratch[il] = s;
        lo = std::min(lo, s);
      }
      if (lateral_inside) {
        const float edge = 0.5F * (scratch[0] + scratch[nl - 1]);
        col.edge_ratio = col.peak > 0.0F ? edge / col.peak : 1.0F;
        const float floor = std::max(lo, edge);
        double sw = 0.0;
        double sx = 0.0;
        for (std::size_t il = 0; il < nl; ++il) {
          const double w = std::max(0.0F, scratch[il] - floor);
          sw += w;
          sx += w * (static_cast<double>(il) * p.step_mm - p.lateral_half_width_mm);
        }
        if (sw > 0.0) {
          col.lateral = true;
          col.lateral_mm = static_cast<float>(sx / sw);
        }
      }
    }
    out.push_back(col);
  }
}

}  // namespace sonoservo::detect
