// Two ridges and the marker window (edge_solve.hpp).
#include "detect/edge_solve.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "tracking/marker_pose.hpp"

namespace sonoservo::detect {
namespace {

constexpr int kGrid = 720;  // 0.5° steps

struct Hypothesis {
  double l0, l1;  // ridge positions
  int i0, i1;     // model ridges they are
  int missing;
};

/// Normalised cost of hypothesis h at θ; +inf when the missing ridge is not at an end.
double cost(const tracking::MarkerModel& m, const Hypothesis& h, double theta, double s,
            const EdgeSolveOptions& o, double& t_out) {
  const tracking::RidgeVector f = m.f(theta);
  const double fm = f[h.missing];
  if (!(fm <= o.edge_zone_mm || fm >= m.length_mm - o.edge_zone_mm)) {
    return std::numeric_limits<double>::infinity();
  }
  const double wl = 1.0 / (o.sigma_l_mm * o.sigma_l_mm);
  const double ws = 1.0 / (o.sigma_s_mm * o.sigma_s_mm);
  const double r0 = h.l0 - f[h.i0];
  const double r1 = h.l1 - f[h.i1];
  const double t = (wl * (r0 + r1) + ws * s) / (2.0 * wl + ws);
  t_out = t;
  const double chi2 = wl * ((r0 - t) * (r0 - t) + (r1 - t) * (r1 - t)) + ws * (s - t) * (s - t);
  return std::sqrt(chi2 / 3.0);
}

}  // namespace

EdgeSolve solve_with_window(const tracking::MarkerModel& m, std::span<const double> ridge_mm,
                            double s_mm, const EdgeSolveOptions& opt) {
  EdgeSolve out;
  if (m.ridge_count != 3 || ridge_mm.size() < 2) return out;
  std::array<double, 4> l{};
  const std::size_t n = std::min<std::size_t>(4, ridge_mm.size());
  std::copy_n(ridge_mm.begin(), n, l.begin());
  // Descending (model order). Insertion sort on at most four values: std::sort over a partial
  // std::array trips GCC 12's -Warray-bounds under the sanitizers.
  for (std::size_t i = 1; i < n; ++i) {
    for (std::size_t j = i; j > 0 && l[j - 1] < l[j]; --j) std::swap(l[j - 1], l[j]);
  }

  // Hypotheses: a pair (larger position first: model order) and the model ridges they are.
  std::array<Hypothesis, 18> hyps{};
  std::size_t nh = 0;
  constexpr std::array<std::array<int, 3>, 3> kAssign{{{0, 1, 2}, {0, 2, 1}, {1, 2, 0}}};
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      for (const auto& as : kAssign) hyps[nh++] = {l[a], l[b], as[0], as[1], as[2]};
    }
  }
  double best = std::numeric_limits<double>::infinity();
  double best_theta = 0.0;
  std::size_t best_h = 0;
  // Best cost per grid angle over all hypotheses, for the alternative.
  std::array<double, kGrid> per_angle{};
  for (int g = 0; g < kGrid; ++g) {
    const double theta = 2.0 * std::numbers::pi * g / kGrid;
    double c_min = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < nh; ++k) {
      double t = 0.0;
      const double c = cost(m, hyps[k], theta, s_mm, opt, t);
      if (c < c_min) c_min = c;
      if (c < best) {
        best = c;
        best_theta = theta;
        best_h = k;
      }
    }
    per_angle[static_cast<std::size_t>(g)] = c_min;
  }
  if (!std::isfinite(best)) return out;
  // Refine θ on the best hypothesis (golden section over ±1 grid step).
  const Hypothesis& h = hyps[best_h];
  double lo = best_theta - 2.0 * std::numbers::pi / kGrid;
  double hi = best_theta + 2.0 * std::numbers::pi / kGrid;
  double t = 0.0;
  for (int it = 0; it < 40; ++it) {
    const double m1 = lo + (hi - lo) * 0.381966;
    const double m2 = hi - (hi - lo) * 0.381966;
    double t1 = 0.0;
    double t2 = 0.0;
    if (cost(m, h, m1, s_mm, opt, t1) < cost(m, h, m2, s_mm, opt, t2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  const double theta = 0.5 * (lo + hi);
  double c = cost(m, h, theta, s_mm, opt, t);
  if (!std::isfinite(c)) c = cost(m, h, best_theta, s_mm, opt, t);
  double alt = std::numeric_limits<double>::infinity();
  for (int g = 0; g < kGrid; ++g) {
    const double a = 2.0 * std::numbers::pi * g / kGrid;
    if (std::abs(tracking::angle_difference_rad(a, theta)) < opt.min_separation_rad) continue;
    alt = std::min(alt, per_angle[static_cast<std::size_t>(g)]);
  }
  out.theta_rad = tracking::wrap_two_pi(std::isfinite(c) ? theta : best_theta);
  out.t_mm = t;
  out.residual = std::isfinite(c) ? c : best;
  out.alternative = alt;
  out.ambiguity = std::isfinite(alt) ? std::min(1.0, (out.residual + 1.0) / (alt + 1.0)) : 0.0;
  out.missing_ridge = h.missing;
  out.used_mm = {h.l0, h.l1};
  out.ok = out.residual <= opt.max_residual && out.ambiguity <= opt.max_ambiguity;
  return out;
}

}  // namespace sonoservo::detect
