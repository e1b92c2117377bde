#include "cli/accuracy_stats.hpp"

#include <algorithm>
#include <cmath>

namespace sonoservo::host {

double rms(std::span<const double> v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double q = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(q));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  const double w = q - static_cast<double>(lo);
  return v[lo] + w * (v[hi] - v[lo]);
}

bool is_gross(const PoseError& e, const GrossLimits& limits) {
  // A NaN error (a pose that could not be compared) is gross too.
  return !(e.axis_deg <= limits.axis_deg) || !(e.tip_mm <= limits.tip_mm) ||
         !(std::abs(e.theta_deg) <= limits.theta_deg);
}

double ErrorSummary::report_rate() const {
  return total > 0 ? static_cast<double>(reported) / static_cast<double>(total) : 0.0;
}

double ErrorSummary::gross_rate() const {
  return reported > 0 ? static_cast<double>(gross) / static_cast<double>(reported) : 0.0;
}

ErrorSummary summarize(std::span<const PoseError> reported, std::size_t total,
                       const GrossLimits& limits) {
  ErrorSummary s;
  s.total = total;
  s.reported = reported.size();
  std::vector<double> axis, tip, theta, t;
  axis.reserve(reported.size());
  tip.reserve(reported.size());
  theta.reserve(reported.size());
  t.reserve(reported.size());
  for (const PoseError& e : reported) {
    axis.push_back(e.axis_deg);
    tip.push_back(e.tip_mm);
    theta.push_back(e.theta_deg);
    t.push_back(e.t_mm);
    if (is_gross(e, limits)) ++s.gross;
  }
  s.tip_rms_mm = rms(tip);
  s.theta_rms_deg = rms(theta);
  s.t_rms_mm = rms(t);
  s.axis_p50_deg = percentile(axis, 50.0);
  s.axis_p95_deg = percentile(std::move(axis), 95.0);
  s.tip_p95_mm = percentile(std::move(tip), 95.0);
  return s;
}

}  // namespace sonoservo::host
