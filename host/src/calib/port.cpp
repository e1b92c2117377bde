#include "calib/port.hpp"
#include "calib/text.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace sonoservo::host::calib {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Lines pivoting by less than this [deg] count as parallel. For two lines at angle θ the
// smallest eigenvalue of (P_1 + P_2) / 2 is sin²(θ/2); the same quantity gives an equivalent
// pivoting angle for any set.
constexpr double kMinPivotDeg = 1.0;

bool valid(const Line3& line) {
  return line.point_mm.allFinite() && line.direction.allFinite() && line.direction.norm() > 1e-12;
}

double distance(const Line3& line, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = line.direction.normalized();
  const Eigen::Vector3d v = p - line.point_mm;
  return (v - d * d.dot(v)).norm();
}

}  // namespace

void PortEstimator::add(const Line3& line, double weight) {
  if (!valid(line) || !std::isfinite(weight) || !(weight > 0.0)) {
    ++rejected_;
    return;
  }
  const Eigen::Vector3d d = line.direction.normalized();
  const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - d * d.transpose();
  const Eigen::Vector3d pa = p * line.point_mm;
  normal_ += weight * p;
  rhs_ += weight * pa;
  sum_apa_ += weight * line.point_mm.dot(pa);
  sum_w_ += weight;
  sum_w2_ += weight * weight;
  ++count_;
}

void PortEstimator::forget(double factor) {
  if (std::isnan(factor)) return;
  const double f = std::clamp(factor, 0.0, 1.0);
  normal_ *= f;
  rhs_ *= f;
  sum_apa_ *= f;
  sum_w_ *= f;
  sum_w2_ *= f * f;
}

void PortEstimator::reset() {
  *this = PortEstimator();
}

PortResult PortEstimator::estimate() const {
  PortResult res;
  res.max_distance_mm = std::numeric_limits<double>::quiet_NaN();
  if (count_ < 2 || !(sum_w_ > 0.0)) {
    res.error = sentence(
        "port: %zu shaft line(s) with weight, at least 2 needed; record the "
        "shaft while it pivots through the port",
        sum_w_ > 0.0 ? count_ : std::size_t{0});
    return res;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(normal_ / sum_w_, Eigen::EigenvaluesOnly);
  const double lambda_min = std::max(es.eigenvalues()(0), 0.0);
  const double pivot_deg = 2.0 * std::asin(std::min(std::sqrt(lambda_min), 1.0)) * 180.0 / kPi;
  if (pivot_deg < kMinPivotDeg) {
    res.error = sentence(
        "port: the shaft lines are (nearly) parallel (about %.2f deg of "
        "pivoting); the shaft must pivot through the port: tilt it by at least "
        "%.0f deg, better 10 or more",
        pivot_deg, kMinPivotDeg);
    return res;
  }
  const Eigen::Matrix3d inv = normal_.inverse();
  res.port_mm = inv * rhs_;
  // Σ w dist² = Σ w (p - a)ᵀ P (p - a) = pᵀ N p - 2 pᵀ b + Σ w aᵀ P a.
  const double rss = std::max(
      res.port_mm.dot(normal_ * res.port_mm) - 2.0 * res.port_mm.dot(rhs_) + sum_apa_, 0.0);
  res.rms_distance_mm = std::sqrt(rss / sum_w_);
  const double n_eff = sum_w_ * sum_w_ / sum_w2_;
  const double dof = 2.0 * n_eff - 3.0;
  if (dof > 0.0) res.covariance_mm2 = rss / dof * inv;
  res.ok = true;
  return res;
}

PortResult estimate_port(std::span<const Line3> lines) {
  PortEstimator est;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (!valid(lines[i])) {
      PortResult res;
      res.error = sentence("port: line %zu has a zero or non-finite direction or point", i);
      return res;
    }
    est.add(lines[i]);
  }
  PortResult res = est.estimate();
  if (!res.ok) return res;
  // Distances, RMS and covariance directly from the lines (the residual from the sums loses
  // digits when the lines pass far from the origin).
  res.distances_mm.resize(lines.size());
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  double sum2 = 0.0;
  res.max_distance_mm = 0.0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const Eigen::Vector3d d = lines[i].direction.normalized();
    normal += Eigen::Matrix3d::Identity() - d * d.transpose();
    res.distances_mm[i] = distance(lines[i], res.port_mm);
    sum2 += res.distances_mm[i] * res.distances_mm[i];
    res.max_distance_mm = std::max(res.max_distance_mm, res.distances_mm[i]);
  }
  const double n = static_cast<double>(lines.size());
  res.rms_distance_mm = std::sqrt(sum2 / n);
  res.covariance_mm2 = sum2 / (2.0 * n - 3.0) * normal.inverse();
  res.ok = true;
  return res;
}

}  // namespace sonoservo::host::calib
