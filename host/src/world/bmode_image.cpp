#include "world/bmode_image.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>

namespace sonoservo::world {

volume::Volume render_bmode_image(const std::vector<BmodeDot>& dots, const BmodeOptions& field,
                                  const BmodeImageOptions& img, std::mt19937_64& rng) {
  const double p = img.pixel_mm > 0.0 ? img.pixel_mm : 0.2;
  volume::VolumeGeometry g;
  g.dims = {static_cast<std::size_t>(std::lround(2.0 * field.half_width_mm / p)) + 1,
            static_cast<std::size_t>(std::lround(field.depth_mm / p)) + 1, 1};
  g.ndims = 2;
  g.spacing_mm = Eigen::Vector3d(p, p, 1.0);
  g.origin_mm = Eigen::Vector3d(-field.half_width_mm, 0.0, 0.0);
  g.direction << 1, 0, 0,  //
      0, 0, -1,            //
      0, 1, 0;             // columns: x̂ (lateral), ẑ (axial), −ŷ
  volume::Volume v;
  v.reset(g, volume::ElementType::kU8);
  const std::size_t nx = g.dims[0];
  const std::size_t ny = g.dims[1];
  std::vector<double> grey(nx * ny);
  std::normal_distribution<double> speckle(img.background, img.speckle_sigma);
  for (double& x : grey) x = speckle(rng);
  for (const BmodeDot& d : dots) {
    if (!d.allFinite()) continue;
    // Within 3 σ of the dot only.
    const double ci = (d.x() + field.half_width_mm) / p;
    const double cj = d.y() / p;
    const double ri = 3.0 * img.psf_lateral_mm / p;
    const double rj = 3.0 * img.psf_axial_mm / p;
    const auto i0 = static_cast<long>(std::floor(ci - ri));
    const auto i1 = static_cast<long>(std::ceil(ci + ri));
    const auto j0 = static_cast<long>(std::floor(cj - rj));
    const auto j1 = static_cast<long>(std::ceil(cj + rj));
    for (long j = std::max(0L, j0); j <= std::min(static_cast<long>(ny) - 1, j1); ++j) {
      for (long i = std::max(0L, i0); i <= std::min(static_cast<long>(nx) - 1, i1); ++i) {
        const double dx = (static_cast<double>(i) - ci) * p / img.psf_lateral_mm;
        const double dz = (static_cast<double>(j) - cj) * p / img.psf_axial_mm;
        grey[static_cast<std::size_t>(j) * nx + static_cast<std::size_t>(i)] +=
            img.dot_peak * std::exp(-0.5 * (dx * dx + dz * dz));
      }
    }
  }
  auto* out = reinterpret_cast<std::uint8_t*>(v.voxels.data());
  for (std::size_t k = 0; k < grey.size(); ++k) {
    out[k] = static_cast<std::uint8_t>(std::clamp(std::lround(grey[k]), 0L, 255L));
  }
  return v;
}

std::vector<BmodeDot> extract_bmode_dots(const volume::Volume& image,
                                         const Eigen::Matrix4d& M_probe_index,
                                         const DotExtractOptions& opt) {
  std::vector<BmodeDot> dots;
  const volume::VolumeGeometry& g = image.geometry;
  const std::span<const std::uint8_t> px = image.view().voxels<std::uint8_t>();
  if (g.dims[2] != 1 || px.empty() || px.size() != g.voxel_count() || !M_probe_index.allFinite()) {
    return dots;
  }
  const std::size_t nx = g.dims[0];
  const std::size_t ny = g.dims[1];
  double sum = 0.0;
  double sq = 0.0;
  for (const std::uint8_t v : px) {
    sum += v;
    sq += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(px.size());
  const double mean = sum / n;
  const double sigma = std::sqrt(std::max(0.0, sq / n - mean * mean));
  const double thr = mean + opt.k_sigma * sigma;
  // 4-connected blobs above the threshold, by an explicit stack (no recursion).
  std::vector<std::uint8_t> seen(px.size(), 0);
  std::vector<std::size_t> stack;
  for (std::size_t start = 0; start < px.size() && dots.size() < opt.max_dots; ++start) {
    if (seen[start] != 0 || px[start] <= thr) continue;
    double w_sum = 0.0;
    double wi = 0.0;
    double wj = 0.0;
    std::size_t count = 0;
    stack.assign(1, start);
    seen[start] = 1;
    while (!stack.empty()) {
      const std::size_t k = stack.back();
      stack.pop_back();
      const std::size_t i = k % nx;
      const std::size_t j = k / nx;
      const double w = px[k] - thr;
      w_sum += w;
      wi += w * static_cast<double>(i);
      wj += w * static_cast<double>(j);
      ++count;
      const auto visit = [&](std::size_t q) {
        if (seen[q] == 0 && px[q] > thr) {
          seen[q] = 1;
          stack.push_back(q);
        }
      };
      if (i > 0) visit(k - 1);
      if (i + 1 < nx) visit(k + 1);
      if (j > 0) visit(k - nx);
      if (j + 1 < ny) visit(k + nx);
    }
    if (count < opt.min_pixels || !(w_sum > 0.0)) continue;
    const Eigen::Vector4d c = M_probe_index * Eigen::Vector4d(wi / w_sum, wj / w_sum, 0.0, 1.0);
    dots.emplace_back(c.x(), c.z());
  }
  return dots;
}

}  // namespace sonoservo::world
