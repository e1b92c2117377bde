#include "calib/ept.hpp"
#include "calib/text.hpp"

#include <Eigen/Core>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

namespace sonoservo::host::calib {

namespace {}  // namespace

PeakResult find_peak(std::span<const double> position_mm, std::span<const double> value,
                     PeakFit fit, std::size_t half_window) {
  PeakResult res;
  res.fit = fit;
  const std::size_t n = position_mm.size();
  if (n != value.size()) {
    res.error = sentence("ept: %zu positions but %zu values; they must be paired", n, value.size());
    return res;
  }
  if (n < 3) {
    res.error = sentence("ept: %zu samples given, at least 3 needed", n);
    return res;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(position_mm[i]) || !std::isfinite(value[i])) {
      res.error = sentence("ept: sample %zu has a non-finite position or value", i);
      return res;
    }
  }
  const double dir = position_mm[1] > position_mm[0] ? 1.0 : -1.0;
  for (std::size_t i = 1; i < n; ++i) {
    if (!(dir * (position_mm[i] - position_mm[i - 1]) > 0.0)) {
      res.error = sentence(
          "ept: the positions are not strictly monotonic (sample %zu at %.3f mm "
          "after %.3f mm); sort the scan and merge repeated positions",
          i, position_mm[i], position_mm[i - 1]);
      return res;
    }
  }
  if (fit == PeakFit::kGaussian) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!(value[i] > 0.0)) {
        res.error = sentence(
            "ept: the Gaussian fit needs values > 0, sample %zu is %g; use the "
            "parabolic fit or remove the baseline offset",
            i, value[i]);
        return res;
      }
    }
  }
  const auto max_it = std::max_element(value.begin(), value.end());
  const auto imax = static_cast<std::size_t>(max_it - value.begin());
  res.sample_index = imax;
  if (imax == 0 || imax == n - 1) {
    res.error = sentence("ept: the peak is at the edge of the scan (z = %.1f mm): extend the scan",
                         position_mm[imax]);
    return res;
  }

  // Least-squares parabola y = c0 + c1 u + c2 u² over the window, u = position - position[imax]
  // (centred for conditioning); y = value or log(value). Vertex at u = -c1 / (2 c2).
  const std::size_t hw = std::max<std::size_t>(half_window, 1);
  const std::size_t lo = imax >= hw ? imax - hw : 0;
  const std::size_t hi = std::min(n - 1, imax + hw);
  const auto m = static_cast<Eigen::Index>(hi - lo + 1);
  Eigen::MatrixX3d a(m, 3);
  Eigen::VectorXd y(m);
  for (std::size_t i = lo; i <= hi; ++i) {
    const auto row = static_cast<Eigen::Index>(i - lo);
    const double u = position_mm[i] - position_mm[imax];
    a.row(row) << 1.0, u, u * u;
    y(row) = fit == PeakFit::kGaussian ? std::log(value[i]) : value[i];
  }
  const Eigen::Vector3d c = a.colPivHouseholderQr().solve(y);
  const double u_lo = std::min(position_mm[lo], position_mm[hi]) - position_mm[imax];
  const double u_hi = std::max(position_mm[lo], position_mm[hi]) - position_mm[imax];
  if (!(c(2) < 0.0)) {
    res.error =
        "ept: the samples around the maximum do not form a peak (the fitted curve "
        "has no maximum); rescan with a finer step or a wider window";
    return res;
  }
  const double u_peak = -c(1) / (2.0 * c(2));
  if (!(u_peak >= u_lo && u_peak <= u_hi)) {
    res.error = sentence(
        "ept: the fitted peak (z = %.2f mm) falls outside the fit window; use "
        "a smaller window",
        position_mm[imax] + u_peak);
    return res;
  }
  const auto curve = [&](double u) {
    const double q = c(0) + c(1) * u + c(2) * u * u;
    return fit == PeakFit::kGaussian ? std::exp(q) : q;
  };
  res.peak_position_mm = position_mm[imax] + u_peak;
  res.peak_value = curve(u_peak);
  double sum2 = 0.0;
  for (std::size_t i = lo; i <= hi; ++i) {
    const double r = curve(position_mm[i] - position_mm[imax]) - value[i];
    sum2 += r * r;
  }
  res.fit_rms = std::sqrt(sum2 / static_cast<double>(m));
  res.ok = true;
  return res;
}

}  // namespace sonoservo::host::calib
