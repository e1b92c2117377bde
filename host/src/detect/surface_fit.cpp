// Height-model and lateral fits of the slice columns (surface_fit.hpp).
#include "detect/surface_fit.hpp"

#include <cmath>
#include <limits>

namespace sonoservo::detect {
namespace {

/// Offset of the profile at z = u − s; NaN where the column is not used.
double profile_offset(const SurfaceProfile& p, double z) {
  if (z > p.shaft_end_mm) return std::numeric_limits<double>::quiet_NaN();
  return (z >= 0.0 && z <= p.length_mm) ? p.step_mm : 0.0;
}

struct LineSums {
  double n = 0, su = 0, suu = 0, sy = 0, suy = 0;
  void add(double u, double y, double w = 1.0) {
    n += w;
    su += w * u;
    suu += w * u * u;
    sy += w * y;
    suy += w * u * y;
  }
  /// y = a + b·u; false when under-determined.
  bool solve(double& a, double& b) const {
    const double det = n * suu - su * su;
    if (n < 3.0 || !(std::abs(det) > 1e-12 * (n * suu + 1.0))) return false;
    b = (n * suy - su * sy) / det;
    a = (sy - b * su) / n;
    return true;
  }
};

/// IRLS (hard clip) of the heights with the profile at s; returns the inlier count.
std::size_t refine_heights(std::span<const Column> cols, const SurfaceProfile& p, double s,
                           double clip, double& a, double& b, double& rms) {
  std::size_t inliers = 0;
  for (int it = 0; it < 4; ++it) {
    LineSums ls;
    double sse = 0.0;
    inliers = 0;
    for (const Column& c : cols) {
      if (!c.surface) continue;
      const double g = profile_offset(p, c.u_mm - s);
      if (std::isnan(g)) continue;
      const double y = c.height_mm - g;
      const double r = y - (a + b * c.u_mm);
      if (std::abs(r) > clip) continue;
      ls.add(c.u_mm, y);
      sse += r * r;
      ++inliers;
    }
    rms = inliers > 0 ? std::sqrt(sse / static_cast<double>(inliers)) : 0.0;
    double na = a;
    double nb = b;
    if (!ls.solve(na, nb)) return 0;
    a = na;
    b = nb;
  }
  return inliers;
}

/// MSAC cost of the profile at s with a fixed line.
double profile_cost(std::span<const Column> cols, const SurfaceProfile& p, double s, double a,
                    double b, double clip) {
  const double tau2 = clip * clip;
  double cost = 0.0;
  for (const Column& c : cols) {
    if (!c.surface) continue;
    const double g = profile_offset(p, c.u_mm - s);
    if (std::isnan(g)) {
      cost += tau2;
      continue;
    }
    const double r = c.height_mm - g - (a + b * c.u_mm);
    cost += std::min(r * r, tau2);
  }
  return cost;
}

}  // namespace

SurfaceFit fit_surface(std::span<const Column> cols, const SurfaceProfile& p, double s_min_mm,
                       double s_max_mm, double clip_mm) {
  SurfaceFit fit;
  if (cols.size() < 8 || !(s_max_mm >= s_min_mm)) return fit;
  const double step = cols.size() > 1 ? cols[1].u_mm - cols[0].u_mm : 1.0;

  // Round 1: least squares for every s (O(n) per s: the columns are few hundred).
  double best_cost = std::numeric_limits<double>::infinity();
  double a = 0.0;
  double b = 0.0;
  double s_best = s_min_mm;
  const auto n_s = static_cast<int>(std::floor((s_max_mm - s_min_mm) / step + 1e-9));
  for (int is = 0; is <= n_s; ++is) {
    const double s = s_min_mm + is * step;
    LineSums ls;
    for (const Column& c : cols) {
      if (!c.surface) continue;
      const double g = profile_offset(p, c.u_mm - s);
      if (!std::isnan(g)) ls.add(c.u_mm, c.height_mm - g);
    }
    double ta = 0.0;
    double tb = 0.0;
    if (!ls.solve(ta, tb)) continue;
    const double cost = profile_cost(cols, p, s, ta, tb, clip_mm);
    if (cost < best_cost) {
      best_cost = cost;
      s_best = s;
      a = ta;
      b = tb;
    }
  }
  if (!std::isfinite(best_cost)) return fit;

  // Round 2: robust line at that s, then s again near it with the robust line, then the line.
  double rms = 0.0;
  if (refine_heights(cols, p, s_best, clip_mm, a, b, rms) == 0) return fit;
  const double s0 = s_best;
  best_cost = std::numeric_limits<double>::infinity();
  const double lo = std::max(s_min_mm, s0 - 3.0);
  const double hi = std::min(s_max_mm, s0 + 3.0);
  const auto n_fine = static_cast<int>(std::floor((hi - lo) / (0.25 * step) + 1e-9));
  for (int is = 0; is <= n_fine; ++is) {
    const double s = lo + is * 0.25 * step;
    const double cost = profile_cost(cols, p, s, a, b, clip_mm);
    if (cost < best_cost) {
      best_cost = cost;
      s_best = s;
    }
  }
  fit.inliers = refine_heights(cols, p, s_best, clip_mm, a, b, rms);
  if (fit.inliers == 0) return fit;
  fit.ok = true;
  fit.a_mm = a;
  fit.b = b;
  fit.s_mm = s_best;
  fit.rms_mm = rms;

  // How far the marker window stands above the shaft line.
  double step_sum = 0.0;
  for (const Column& c : cols) {
    if (!c.surface) continue;
    const double z = c.u_mm - s_best;
    if (z < 0.5 || z > p.length_mm - 0.5) continue;
    step_sum += c.height_mm - (a + b * c.u_mm);
    ++fit.marker_columns;
  }
  fit.marker_step_mm =
      fit.marker_columns > 0 ? step_sum / static_cast<double>(fit.marker_columns) : 0.0;

  // Lateral centre line over the shaft and the marker.
  double c0 = 0.0;
  double e = 0.0;
  for (int it = 0; it < 4; ++it) {
    LineSums ls;
    std::size_t n = 0;
    for (const Column& c : cols) {
      if (!c.surface || !c.lateral) continue;
      if (c.u_mm - s_best > p.shaft_end_mm) continue;
      const double r = c.lateral_mm - (c0 + e * c.u_mm);
      if (it > 0 && std::abs(r) > clip_mm) continue;
      ls.add(c.u_mm, c.lateral_mm);
      ++n;
    }
    double nc = c0;
    double ne = e;
    if (!ls.solve(nc, ne)) break;
    c0 = nc;
    e = ne;
    fit.lateral_ok = true;
    fit.lateral_inliers = n;
  }
  fit.c_mm = c0;
  fit.e = e;
  return fit;
}

}  // namespace sonoservo::detect
