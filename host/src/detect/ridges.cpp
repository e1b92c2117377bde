// Ridge positions from the filtered surface contour (ridges.hpp).
#include "detect/ridges.hpp"

#include <algorithm>
#include <cmath>

namespace sonoservo::detect {

RidgeSearch find_ridges(std::span<const Column> cols, const SurfaceFit& fit,
                        const SurfaceProfile& profile, const RidgeOptions& opt,
                        std::vector<float>& scratch) {
  RidgeSearch out;
  if (!fit.ok || cols.size() < 3) return out;
  const double step = cols[1].u_mm - cols[0].u_mm;
  if (!(step > 0.0)) return out;
  const double u0 = cols[0].u_mm;
  const double lo_u = fit.s_mm - opt.margin_mm;
  const double hi_u = fit.s_mm + profile.length_mm + opt.margin_mm;
  const auto first = static_cast<std::ptrdiff_t>(std::max(0.0, std::ceil((lo_u - u0) / step)));
  const auto last = std::min(static_cast<std::ptrdiff_t>(cols.size()) - 1,
                             static_cast<std::ptrdiff_t>(std::floor((hi_u - u0) / step)));
  if (last - first < 4) return out;
  const auto n = static_cast<std::size_t>(last - first + 1);

  // Contour above the sleeve level; gaps filled with the last value (or 0 at the start).
  const auto radius = static_cast<std::size_t>(std::ceil(3.0 * opt.smooth_sigma_mm / step));
  scratch.resize(2 * n + 2 * radius + 1);
  float* raw = scratch.data();
  float* smooth = raw + n;
  float* taps = smooth + n;
  // Median echo of the window (the bare sleeve: ridges cover a small part of it).
  float median_peak = 1.0F;
  if (opt.signal != RidgeSignal::kHeight) {
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Column& c = cols[static_cast<std::size_t>(first) + i];
      if (c.surface) smooth[m++] = c.peak;
    }
    if (m > 0) {
      std::nth_element(smooth, smooth + m / 2, smooth + m);
      median_peak = std::max(1.0F, smooth[m / 2]);
    }
  }
  float last_value = 0.0F;
  for (std::size_t i = 0; i < n; ++i) {
    const Column& c = cols[static_cast<std::size_t>(first) + i];
    if (c.surface) {
      // Relative to the surface without ridges: the sleeve inside the window, the shaft
      // beyond its ends (so a ridge at the very end of the sleeve is still a maximum). The
      // shaft's steel echo is not compared with the sleeve's.
      const double z = c.u_mm - fit.s_mm;
      const bool on_sleeve = z >= 0.0 && z <= profile.length_mm;
      const auto height = static_cast<float>(c.height_mm - (fit.a_mm + fit.b * c.u_mm) -
                                             (on_sleeve ? profile.step_mm : 0.0));
      const float echo = on_sleeve ? c.peak / median_peak - 1.0F : 0.0F;
      switch (opt.signal) {
        case RidgeSignal::kHeight:
          last_value = height;
          break;
        case RidgeSignal::kIntensity:
          last_value = echo;
          break;
        case RidgeSignal::kCombined:
          last_value = height / 0.5F + static_cast<float>(opt.echo_weight) * echo;
          break;
      }
    }
    raw[i] = last_value;
  }
  // Gaussian filter, clamp to edge.
  double tap_sum = 0.0;
  const double sig = std::max(1e-6, opt.smooth_sigma_mm / step);
  for (std::size_t k = 0; k <= 2 * radius; ++k) {
    const double d = static_cast<double>(k) - static_cast<double>(radius);
    taps[k] = static_cast<float>(std::exp(-0.5 * d * d / (sig * sig)));
    tap_sum += taps[k];
  }
  for (std::size_t i = 0; i < n; ++i) {
    double acc = 0.0;
    for (std::size_t k = 0; k <= 2 * radius; ++k) {
      const auto j = std::clamp<std::ptrdiff_t>(
          static_cast<std::ptrdiff_t>(i + k) - static_cast<std::ptrdiff_t>(radius), 0,
          static_cast<std::ptrdiff_t>(n) - 1);
      acc += taps[k] * raw[static_cast<std::size_t>(j)];
    }
    smooth[i] = static_cast<float>(acc / tap_sum);
  }

  // Local maxima, strongest first, at least min_gap apart.
  std::array<double, kMaxRidgeCandidates> taken{};
  std::size_t taken_n = 0;
  for (;;) {
    double best = -1e9;
    std::size_t at = 0;
    for (std::size_t i = 1; i + 1 < n; ++i) {
      if (!(smooth[i] >= smooth[i - 1] && smooth[i] > smooth[i + 1])) continue;
      const double u = u0 + (static_cast<double>(first) + static_cast<double>(i)) * step;
      bool near = false;
      for (std::size_t k = 0; k < taken_n; ++k)
        near = near || std::abs(u - taken[k]) < opt.min_gap_mm;
      if (near || taken_n >= kMaxRidgeCandidates) {
        continue;
      }
      if (smooth[i] > best) {
        best = smooth[i];
        at = i;
      }
    }
    if (best <= -1e9) break;
    if (best < opt.min_height_mm || taken_n >= kMaxRidgeCandidates) {
      out.strongest_rejected_mm = std::max(out.strongest_rejected_mm, best);
      break;
    }
    const float a = smooth[at - 1];
    const float b = smooth[at];
    const float c = smooth[at + 1];
    const float den = a - 2.0F * b + c;
    const double off = den < 0.0F ? std::clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0.0;
    const double u = u0 + (static_cast<double>(first) + static_cast<double>(at) + off) * step;
    taken[taken_n] = u;
    out.u_mm[taken_n] = u;
    out.height_mm[taken_n] = b;
    ++taken_n;
  }
  out.found = static_cast<int>(taken_n);
  return out;
}

}  // namespace sonoservo::detect
