#include "calib/pivot.hpp"
#include "calib/text.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

namespace sonoservo::host::calib {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kMinSchurEigen = 1e-3;  // of I - MᵀM: below it the tip is undetermined
constexpr double kChi3Median = 1.5382;   // median of a 3-D standard Gaussian's norm
constexpr double kMinScaleMm = 1e-6;     // floor of the robust scale (noise-free data)
constexpr double kConvergedMm = 1e-4;    // IRLS stops once the solution moves less

// Twice the largest angle [deg] of a pose from the chordal mean rotation (the projection of
// the mean matrix onto SO(3)): the largest pairwise angle for a symmetric sweep, O(n).
double rotation_spread_deg(std::span<const Iso3> poses) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const auto& p : poses) sum += p.linear();
  const Eigen::Matrix3d mean = nearest_rotation(sum);
  double spread = 0.0;
  for (const auto& p : poses) spread = std::max(spread, rotation_distance(mean, p.linear()));
  return 2.0 * spread * 180.0 / kPi;
}

// Smallest eigenpair of I - MᵀM with M the weighted mean rotation: the Schur complement of
// the tip block of AᵀWA / Σw. A zero eigenvalue means the tip is free along that direction.
std::pair<double, Eigen::Vector3d> tip_information(std::span<const Iso3> poses,
                                                   const std::vector<double>& w) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  double sw = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    m += w[i] * poses[i].linear();
    sw += w[i];
  }
  m /= sw;
  const Eigen::Matrix3d s = Eigen::Matrix3d::Identity() - m.transpose() * m;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(s);
  return {es.eigenvalues()(0), es.eigenvectors().col(0)};
}

// AᵀDA for D = diag(d_i ⊗ I3), A_i = [R_i  -I].
Matrix6d normal_matrix(std::span<const Iso3> poses, const std::vector<double>& d) {
  Matrix6d n = Matrix6d::Zero();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Matrix3d r = poses[i].linear();
    n.topLeftCorner<3, 3>() += d[i] * Eigen::Matrix3d::Identity();
    n.topRightCorner<3, 3>() -= d[i] * r.transpose();
    n.bottomLeftCorner<3, 3>() -= d[i] * r;
    n.bottomRightCorner<3, 3>() += d[i] * Eigen::Matrix3d::Identity();
  }
  return n;
}

// Weighted least squares of [R_i -I] x = -t_i by Householder QR of the
// stacked, row-scaled system √w_i [R_i -I] x = -√w_i t_i.
Vector6d solve(std::span<const Iso3> poses, const std::vector<double>& w) {
  const auto rows = static_cast<Eigen::Index>(3 * poses.size());
  Eigen::Matrix<double, Eigen::Dynamic, 6> a(rows, 6);
  Eigen::VectorXd b(rows);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const double sw = std::sqrt(w[i]);
    const auto row = static_cast<Eigen::Index>(3 * i);
    a.block<3, 3>(row, 0) = sw * poses[i].linear();
    a.block<3, 3>(row, 3) = -sw * Eigen::Matrix3d::Identity();
    b.segment<3>(row) = -sw * poses[i].translation();
  }
  return a.householderQr().solve(b);
}

std::vector<double> distances(std::span<const Iso3> poses, const Vector6d& x) {
  std::vector<double> d(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    d[i] = (poses[i] * Eigen::Vector3d(x.head<3>()) - x.tail<3>()).norm();
  }
  return d;
}

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::size_t count_positive(const std::vector<double>& w) {
  return static_cast<std::size_t>(
      std::count_if(w.begin(), w.end(), [](double x) { return x > 0; }));
}

}  // namespace

PivotResult calibrate_pivot(std::span<const Iso3> tracker_stylus, const PivotOptions& options) {
  PivotResult res;
  const std::size_t n = tracker_stylus.size();
  if (n < 4) {
    res.error = sentence(
        "pivot: %zu poses given, at least 4 needed (record a few hundred while "
        "rotating the stylus about the pivot)",
        n);
    return res;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!tracker_stylus[i].matrix().allFinite()) {
      res.error = sentence("pivot: pose %zu has a non-finite value", i);
      return res;
    }
  }
  res.rotation_spread_deg = rotation_spread_deg(tracker_stylus);
  if (!(res.rotation_spread_deg >= options.min_spread_deg)) {
    res.error = sentence(
        "pivot: the stylus barely rotates (%.1f deg spread); rotate it over at "
        "least %.0f deg about the pivot, about two different axes",
        res.rotation_spread_deg, 2.0 * options.min_spread_deg);
    return res;
  }
  std::vector<double> w(n, 1.0);
  const auto [info, free_dir] = tip_information(tracker_stylus, w);
  if (info < kMinSchurEigen) {
    res.error = sentence(
        "pivot: the stylus rotates about a single axis only, so the tip is not "
        "determined along (%.2f, %.2f, %.2f) in the stylus frame; also tilt it "
        "about a second axis",
        free_dir.x(), free_dir.y(), free_dir.z());
    return res;
  }

  // IRLS with Tukey biweights on the residual distance d_i, the scale re-estimated each round
  // from the median distance: w_i = (1 - (d_i / c)²)² for d_i < c = tukey_c · s, else 0.
  Vector6d x = solve(tracker_stylus, w);
  for (int iter = 0; iter < options.irls_iterations; ++iter) {
    const std::vector<double> d = distances(tracker_stylus, x);
    const double s = std::max(median(d) / kChi3Median, kMinScaleMm);
    const double c = options.tukey_c * s;
    std::vector<double> next(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double u = d[i] / c;
      next[i] = u < 1.0 ? (1.0 - u * u) * (1.0 - u * u) : 0.0;
    }
    if (count_positive(next) < 4 || tip_information(tracker_stylus, next).first < kMinSchurEigen) {
      break;  // the reweighting would leave too little: keep the previous solution
    }
    w = std::move(next);
    const Vector6d x_next = solve(tracker_stylus, w);
    const double step = (x_next - x).norm();
    x = x_next;
    if (step < kConvergedMm) break;
  }

  res.tip_stylus_mm = x.head<3>();
  res.pivot_tracker_mm = x.tail<3>();
  res.residuals_mm = distances(tracker_stylus, x);
  res.weights = w;
  const std::size_t used = count_positive(w);
  double sum = 0.0;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(w[i] > 0.0)) continue;
    sum += res.residuals_mm[i];
    sum2 += res.residuals_mm[i] * res.residuals_mm[i];
    res.max_mm = std::max(res.max_mm, res.residuals_mm[i]);
  }
  res.mean_mm = sum / static_cast<double>(used);
  res.rms_mm = std::sqrt(sum2 / static_cast<double>(used));

  // Weighted-LSQ covariance with homoscedastic noise: s² (AᵀWA)⁻¹ (AᵀW²A) (AᵀWA)⁻¹.
  const double dof = 3.0 * static_cast<double>(used) - 6.0;
  const double s2 = dof > 0.0 ? sum2 / dof : 0.0;
  std::vector<double> w2(n);
  for (std::size_t i = 0; i < n; ++i) w2[i] = w[i] * w[i];
  const Matrix6d inv = normal_matrix(tracker_stylus, w).inverse();
  const Matrix6d cov = s2 * inv * normal_matrix(tracker_stylus, w2) * inv;
  res.tip_covariance_mm2 = cov.topLeftCorner<3, 3>();
  res.ok = true;
  return res;
}

}  // namespace sonoservo::host::calib
