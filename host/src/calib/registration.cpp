#include "calib/registration.hpp"
#include "calib/text.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

namespace sonoservo::host::calib {

namespace {

constexpr double kCollinearRatio = 1e-3;  // 2nd / 1st singular value of the centred set
constexpr double kCoincidentMm = 1e-9;    // RMS spread below which the points coincide
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Why the points picked by idx cannot be registered ("" when they can): they all coincide, or
// they are collinear (second singular value of the centred set tiny against the first).
std::string shape_problem(std::span<const Eigen::Vector3d> pts, const std::vector<std::size_t>& idx,
                          const char* which) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const std::size_t i : idx) c += pts[i];
  c /= static_cast<double>(idx.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const std::size_t i : idx) scatter += (pts[i] - c) * (pts[i] - c).transpose();
  // Eigenvalues of the scatter matrix are the squared singular values of the centred set.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter, Eigen::EigenvaluesOnly);
  const double s1 = std::sqrt(std::max(es.eigenvalues()(2), 0.0));
  const double s2 = std::sqrt(std::max(es.eigenvalues()(1), 0.0));
  const double rms_spread = s1 / std::sqrt(static_cast<double>(idx.size()));
  if (!(rms_spread > kCoincidentMm)) {
    return std::string("registration: the ") + which +
           " points all coincide; the fiducials must be distinct and spread out";
  }
  if (s2 / s1 < kCollinearRatio) {
    return std::string("registration: the ") + which +
           sentence(
               " points are collinear (2nd/1st singular value %.2g < %.0e); use at least 3 "
               "fiducials that are not on one line",
               s2 / s1, kCollinearRatio);
  }
  return {};
}

// Least-squares rigid transform over the points in idx: Arun, Huang & Blostein 1987 with the
// reflection guard of Umeyama 1991 (R = V diag(1, 1, det(V U^T)) U^T).
Iso3 fit(std::span<const Eigen::Vector3d> moving, std::span<const Eigen::Vector3d> fixed,
         const std::vector<std::size_t>& idx) {
  Eigen::Vector3d cm = Eigen::Vector3d::Zero();
  Eigen::Vector3d cf = Eigen::Vector3d::Zero();
  for (const std::size_t i : idx) {
    cm += moving[i];
    cf += fixed[i];
  }
  const double n = static_cast<double>(idx.size());
  cm /= n;
  cf /= n;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (const std::size_t i : idx) h += (moving[i] - cm) * (fixed[i] - cf).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  return make_iso(r, cf - r * cm);
}

std::vector<std::size_t> indices_of(const std::vector<bool>& mask, std::size_t skip) {
  std::vector<std::size_t> idx;
  idx.reserve(mask.size());
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] && i != skip) idx.push_back(i);
  }
  return idx;
}

bool registrable(std::span<const Eigen::Vector3d> moving, std::span<const Eigen::Vector3d> fixed,
                 const std::vector<std::size_t>& idx) {
  return idx.size() >= 3 && shape_problem(moving, idx, "moving").empty() &&
         shape_problem(fixed, idx, "fixed").empty();
}

}  // namespace

RegistrationResult register_points(std::span<const Eigen::Vector3d> moving,
                                   std::span<const Eigen::Vector3d> fixed,
                                   const RegistrationOptions& options) {
  RegistrationResult res;
  const std::size_t n = moving.size();
  const std::size_t min_points = std::max<std::size_t>(options.min_points, 3);
  if (n != fixed.size()) {
    res.error = sentence(
        "registration: %zu moving points but %zu fixed points; the two sets "
        "must be paired one to one",
        n, fixed.size());
    return res;
  }
  if (n < min_points) {
    res.error = sentence("registration: %zu point pairs given, at least %zu needed", n, min_points);
    return res;
  }
  if (!std::isfinite(options.outlier_threshold_mm) || options.outlier_threshold_mm < 0.0) {
    res.error = "registration: the outlier threshold must be a finite value >= 0 mm (0 = off)";
    return res;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!moving[i].allFinite() || !fixed[i].allFinite()) {
      res.error = sentence("registration: point pair %zu has a non-finite coordinate", i);
      return res;
    }
  }
  std::vector<bool> mask(n, true);
  std::vector<std::size_t> idx = indices_of(mask, n);
  for (const char* which : {"moving", "fixed"}) {
    const std::string problem = shape_problem(which[0] == 'm' ? moving : fixed, idx, which);
    if (!problem.empty()) {
      res.error = problem;
      return res;
    }
  }

  // Fit, then drop the worst inlier while it exceeds the threshold (one per round, bounded by
  // n rounds), as long as more than min_points remain and the rest is still registrable.
  Iso3 t = fit(moving, fixed, idx);
  std::vector<double> resid(n);
  for (std::size_t round = 0; round < n; ++round) {
    for (std::size_t i = 0; i < n; ++i) resid[i] = (t * moving[i] - fixed[i]).norm();
    if (options.outlier_threshold_mm <= 0.0 || idx.size() <= min_points) break;
    std::size_t worst = idx.front();
    for (const std::size_t i : idx) {
      if (resid[i] > resid[worst]) worst = i;
    }
    if (!(resid[worst] > options.outlier_threshold_mm)) break;
    std::vector<bool> trial = mask;
    trial[worst] = false;
    std::vector<std::size_t> trial_idx = indices_of(trial, n);
    if (!registrable(moving, fixed, trial_idx)) break;
    mask = std::move(trial);
    idx = std::move(trial_idx);
    t = fit(moving, fixed, idx);
  }

  res.fixed_moving = t;
  res.residuals_mm = resid;
  res.inlier = mask;
  res.inliers = idx.size();
  double sum = 0.0;
  double sum2 = 0.0;
  for (const std::size_t i : idx) {
    sum += resid[i];
    sum2 += resid[i] * resid[i];
    res.fre_max_mm = std::max(res.fre_max_mm, resid[i]);
  }
  const double m = static_cast<double>(idx.size());
  res.fre_mean_mm = sum / m;
  res.fre_rms_mm = std::sqrt(sum2 / m);

  res.loo_tre_mm.assign(n, kNaN);
  for (std::size_t i = 0; i < n; ++i) {
    if (!mask[i]) {
      res.loo_tre_mm[i] = resid[i];
      continue;
    }
    const std::vector<std::size_t> others = indices_of(mask, i);
    if (!registrable(moving, fixed, others)) continue;
    res.loo_tre_mm[i] = (fit(moving, fixed, others) * moving[i] - fixed[i]).norm();
  }
  res.ok = true;
  return res;
}

double predicted_tre_rms(std::span<const Eigen::Vector3d> fiducials, double fle_rms_mm,
                         const Eigen::Vector3d& target) {
  const std::size_t n = fiducials.size();
  if (n < 3 || !std::isfinite(fle_rms_mm) || !target.allFinite()) return kNaN;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : fiducials) c += p;
  c /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : fiducials) cov += (p - c) * (p - c).transpose();
  cov /= static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  if (!(es.eigenvalues()(1) > 0.0)) return kNaN;
  // Fitzpatrick, West & Maurer 1998: <TRE²> = <FLE²>/N (1 + 1/3 Σ_k d_k²/f_k²), where d_k and
  // f_k are distances from principal axis k (eigenvector u_k of the fiducial covariance):
  // f_k² = mean |x|² - (x·u_k)² = trace(cov) - λ_k, d_k² = |r|² - (r·u_k)².
  const Eigen::Vector3d r = target - c;
  const double trace = es.eigenvalues().sum();
  double sum = 0.0;
  for (Eigen::Index k = 0; k < 3; ++k) {
    const double f2 = trace - es.eigenvalues()(k);
    const double proj = r.dot(es.eigenvectors().col(k));
    const double d2 = r.squaredNorm() - proj * proj;
    sum += d2 / f2;
  }
  const double tre2 = fle_rms_mm * fle_rms_mm / static_cast<double>(n) * (1.0 + sum / 3.0);
  return std::sqrt(tre2);
}

double expected_fre_rms(std::size_t n, double fle_rms_mm) {
  if (n < 3) return kNaN;
  return std::sqrt(1.0 - 2.0 / static_cast<double>(n)) * fle_rms_mm;
}

}  // namespace sonoservo::host::calib
