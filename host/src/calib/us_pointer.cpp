#include "calib/us_pointer.hpp"
#include "calib/text.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

namespace sonoservo::host::calib {
namespace {

constexpr double kPi = 3.14159265358979323846;

using Mat9 = Eigen::Matrix<double, 9, 9>;
using Vec9 = Eigen::Matrix<double, 9, 1>;

bool finite_iso(const Iso3& t) {
  return t.matrix().allFinite();
}

// Parameters: rotation (left perturbation exp(w) R), image origin t [mm], scales s [mm/px].
struct Model {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
};

// One observation with the axial factor folded in: m = (u, v k, w), p = tip in marker frame.
struct Point {
  Eigen::Vector3d m;
  Eigen::Vector3d p;
};

Eigen::Vector3d residual(const Model& x, const Point& pt) {
  return x.r * x.s.cwiseProduct(pt.m) + x.t - pt.p;
}

double cost(const Model& x, const std::vector<Point>& pts) {
  double c = 0.0;
  for (const Point& pt : pts) c += residual(x, pt).squaredNorm();
  return c;
}

// Normal equations over the 9 parameters [w, t, s]; inactive ones pinned (identity row).
void normal_equations(const Model& x, const std::vector<Point>& pts,
                      const Eigen::Matrix<bool, 9, 1>& active, Mat9& h, Vec9& g) {
  h.setZero();
  g.setZero();
  for (const Point& pt : pts) {
    const Eigen::Vector3d q = x.r * x.s.cwiseProduct(pt.m);
    Eigen::Matrix<double, 3, 9> j;
    j.block<3, 3>(0, 0) = -skew(q);
    j.block<3, 3>(0, 3).setIdentity();
    for (int k = 0; k < 3; ++k) j.col(6 + k) = x.r.col(k) * pt.m(k);
    for (int k = 0; k < 9; ++k) {
      if (!active(k)) j.col(k).setZero();
    }
    const Eigen::Vector3d r = q + x.t - pt.p;
    h.noalias() += j.transpose() * j;
    g.noalias() += j.transpose() * r;
  }
  for (int k = 0; k < 9; ++k) {
    if (!active(k)) {
      h.row(k).setZero();
      h.col(k).setZero();
      h(k, k) = 1.0;
      g(k) = 0.0;
    }
  }
}

Model apply(const Model& x, const Vec9& d) {
  Model y = x;
  y.r = nearest_rotation(exp_so3(d.segment<3>(0)) * x.r);
  y.t += d.segment<3>(3);
  y.s += d.segment<3>(6);
  return y;
}

// Levenberg-Marquardt (Marquardt's diagonal scaling); returns the iterations used.
int refine(Model& x, const std::vector<Point>& pts, const Eigen::Matrix<bool, 9, 1>& active,
           int max_iterations) {
  double lambda = 1e-3;
  double c = cost(x, pts);
  int it = 0;
  for (; it < max_iterations; ++it) {
    Mat9 h;
    Vec9 g;
    normal_equations(x, pts, active, h, g);
    bool accepted = false;
    for (int tries = 0; tries < 20 && !accepted; ++tries) {
      Mat9 a = h;
      for (int k = 0; k < 9; ++k) a(k, k) += lambda * std::max(h(k, k), 1e-12);
      const Vec9 d = -a.ldlt().solve(g);
      const Model y = apply(x, d);
      const double cy = cost(y, pts);
      if (std::isfinite(cy) && cy <= c) {
        const double gain = c - cy;
        x = y;
        accepted = true;
        lambda = std::max(lambda / 10.0, 1e-12);
        if (gain <= 1e-14 * (c + 1e-12) || d.norm() < 1e-12) return it + 1;
        c = cy;
      } else {
        lambda *= 10.0;
      }
    }
    if (!accepted) break;
  }
  return it;
}

// Closed-form start: p = A m + t by linear least squares (A = R diag(s) restricted to the
// image's dim columns), then R from the normalised columns (Gram-Schmidt via SVD projection).
Model linear_start(const std::vector<Point>& pts, int dim, const UsPointerOptions& o) {
  const auto n = static_cast<Eigen::Index>(pts.size());
  Eigen::MatrixXd x(n, dim + 1);
  Eigen::MatrixXd y(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Point& pt = pts[static_cast<std::size_t>(i)];
    x.block(i, 0, 1, dim) = pt.m.head(dim).transpose();
    x(i, dim) = 1.0;
    y.row(i) = pt.p.transpose();
  }
  const Eigen::MatrixXd b = x.colPivHouseholderQr().solve(y);
  const Eigen::MatrixXd a = b.topRows(dim).transpose();  // 3 x dim
  Model m;
  m.t = b.row(dim).transpose();
  Eigen::Matrix3d cols = Eigen::Matrix3d::Zero();
  for (int k = 0; k < dim; ++k) {
    const double len = a.col(k).norm();
    m.s(k) = len;
    cols.col(k) = a.col(k) / std::max(len, 1e-300);
  }
  if (dim == 2) cols.col(2) = cols.col(0).cross(cols.col(1));
  m.r = nearest_rotation(cols);
  if (o.fix_scale) m.s = Eigen::Vector3d(o.sx_mm_px, o.sy_mm_px, dim == 3 ? o.sz_mm_px : 0.0);
  if (dim == 2) m.s(2) = 0.0;
  return m;
}

// Spread of the pixel cloud: smallest over largest principal standard deviation.
std::string check_spread(const std::vector<Point>& pts, int dim) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Point& pt : pts) mean += pt.m;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (const Point& pt : pts) c += (pt.m - mean) * (pt.m - mean).transpose();
  c /= static_cast<double>(pts.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();  // ascending
  const double largest = ev(2);
  const double smallest = dim == 2 ? ev(1) : ev(0);
  if (largest < 2.0) {
    return sentence(
        "us_pointer: the tip's image positions barely move (%.2f px spread); move the "
        "tip over the whole image between observations",
        largest);
  }
  if (smallest < 0.02 * largest) {
    if (dim == 2) {
      return sentence(
          "us_pointer: the tip's image positions lie on a line (%.2f px across it vs "
          "%.1f px along it); spread the tip over the image plane, not along one line",
          smallest, largest);
    }
    return sentence(
        "us_pointer: the tip's voxel positions lie in a plane (%.2f px across it vs "
        "%.1f px along it); spread the tip over the volume",
        smallest, largest);
  }
  return {};
}

UsPointerResult calibrate(std::span<const Eigen::Vector3d> tip_ref, std::span<const Iso3> poses,
                          std::span<const Eigen::Vector3d> pix, int dim,
                          const UsPointerOptions& o) {
  UsPointerResult res;
  const std::size_t min_points = dim == 2 ? 4 : 5;
  if (tip_ref.size() != poses.size() || tip_ref.size() != pix.size()) {
    res.error = "us_pointer: the tip positions, probe poses and pixels differ in number (" +
                std::to_string(tip_ref.size()) + ", " + std::to_string(poses.size()) + ", " +
                std::to_string(pix.size()) + "); give one of each per observation";
    return res;
  }
  if (tip_ref.size() < min_points) {
    res.error = "us_pointer: " + std::to_string(tip_ref.size()) +
                " observations are too few; collect at least " + std::to_string(min_points) +
                " (the report used 60)";
    return res;
  }
  if (!(std::isfinite(o.c_medium_m_s) && std::isfinite(o.c_scanner_m_s) && o.c_medium_m_s > 0.0 &&
        o.c_scanner_m_s > 0.0)) {
    res.error = "us_pointer: the speeds of sound must be positive numbers in m/s (medium " +
                sentence("%g, scanner %g)", o.c_medium_m_s, o.c_scanner_m_s);
    return res;
  }
  if (o.fix_scale && !(o.sx_mm_px > 0.0 && o.sy_mm_px > 0.0 && std::isfinite(o.sx_mm_px) &&
                       std::isfinite(o.sy_mm_px) &&
                       (dim == 2 || (o.sz_mm_px > 0.0 && std::isfinite(o.sz_mm_px))))) {
    res.error = "us_pointer: fix_scale needs positive pixel spacings sx, sy" +
                std::string(dim == 3 ? ", sz" : "") + " in mm/px";
    return res;
  }
  for (std::size_t i = 0; i < tip_ref.size(); ++i) {
    if (!tip_ref[i].allFinite() || !finite_iso(poses[i]) || !pix[i].allFinite()) {
      res.error = "us_pointer: observation " + std::to_string(i) +
                  " has a non-finite tip position, probe pose or pixel";
      return res;
    }
    const Eigen::Matrix3d rr = poses[i].linear();
    if ((rr.transpose() * rr - Eigen::Matrix3d::Identity()).norm() > 1e-6) {
      res.error = "us_pointer: probe pose " + std::to_string(i) +
                  " is not a rigid transform (its rotation part is not orthonormal)";
      return res;
    }
  }
  const double k = o.c_medium_m_s / o.c_scanner_m_s;
  res.axial_factor = k;
  std::vector<Point> all(tip_ref.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    all[i].m = Eigen::Vector3d(pix[i](0), pix[i](1) * k, dim == 3 ? pix[i](2) : 0.0);
    all[i].p = poses[i].inverse(Eigen::Isometry) * tip_ref[i];
  }
  if (std::string e = check_spread(all, dim); !e.empty()) {
    res.error = std::move(e);
    return res;
  }

  Eigen::Matrix<bool, 9, 1> active;
  active.setConstant(true);
  for (int j = 0; j < 3; ++j) active(6 + j) = !o.fix_scale && j < dim;

  std::vector<bool> keep(all.size(), true);
  Model x;
  std::vector<Point> used;
  for (std::size_t pass = 0; pass <= all.size(); ++pass) {
    used.clear();
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (keep[i]) used.push_back(all[i]);
    }
    if (used.size() < min_points) {
      res.error = "us_pointer: only " + std::to_string(used.size()) +
                  " observations are within the outlier threshold of " +
                  sentence("%.2f mm; ", o.outlier_threshold_mm) +
                  "raise the threshold or check the tip segmentation and the probe pose stream";
      return res;
    }
    x = linear_start(used, dim, o);
    res.iterations = refine(x, used, active, o.max_iterations);
    if (!(o.outlier_threshold_mm > 0.0)) break;
    // Drop only the worst one per round: one gross outlier inflates every residual.
    std::size_t worst = all.size();
    double worst_mm = o.outlier_threshold_mm;
    for (std::size_t i = 0; i < all.size(); ++i) {
      const double e = residual(x, all[i]).norm();
      if (keep[i] && e > worst_mm) {
        worst = i;
        worst_mm = e;
      }
    }
    if (worst == all.size()) break;
    keep[worst] = false;
  }
  if (!x.r.allFinite() || !x.t.allFinite() || !x.s.allFinite()) {
    res.error = "us_pointer: the fit diverged (non-finite parameters); check the input units";
    return res;
  }
  for (int j = 0; j < dim; ++j) {
    if (!(x.s(j) > 0.0)) {
      res.error =
          "us_pointer: the fitted pixel spacing came out non-positive; the image axes "
          "look mirrored (u must grow to the image's right, v with depth)";
      return res;
    }
  }

  res.marker_image = make_iso(x.r, x.t);
  res.sx_mm_px = x.s(0);
  res.sy_mm_px = x.s(1);
  res.sz_mm_px = dim == 3 ? x.s(2) : 0.0;
  res.residuals_mm.resize(all.size());
  Eigen::Vector3d axes_ss = Eigen::Vector3d::Zero();
  double ss = 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Eigen::Vector3d r = residual(x, all[i]);
    res.residuals_mm[i] = r.norm();
    if (!keep[i]) {
      res.outliers.push_back(i);
      continue;
    }
    axes_ss += (x.r.transpose() * r).cwiseAbs2();
    ss += r.squaredNorm();
    sum += r.norm();
    res.max_mm = std::max(res.max_mm, r.norm());
  }
  const auto n = static_cast<double>(used.size());
  res.points = used.size();
  res.rms_mm = std::sqrt(ss / n);
  res.mean_mm = sum / n;
  res.residual_rms_image_mm = (axes_ss / n).cwiseSqrt();

  // Precision from the Jacobian at the solution: sigma^2 (J^T J)^-1.
  const double p = 6.0 + (o.fix_scale ? 0.0 : static_cast<double>(dim));
  const double sigma2 = ss / std::max(3.0 * n - p, 1.0);
  Mat9 h;
  Vec9 g;
  normal_equations(x, used, active, h, g);
  const Mat9 cov = sigma2 * h.ldlt().solve(Mat9::Identity());
  res.rotation_sd_deg = std::sqrt(std::max(cov.block<3, 3>(0, 0).trace(), 0.0)) * 180.0 / kPi;
  res.translation_sd_mm = std::sqrt(std::max(cov.block<3, 3>(3, 3).trace(), 0.0));
  for (int j = 0; j < 3; ++j) {
    res.scale_sd_percent(j) =
        active(6 + j) ? 100.0 * std::sqrt(std::max(cov(6 + j, 6 + j), 0.0)) / x.s(j) : 0.0;
  }
  res.ok = true;
  return res;
}

}  // namespace

UsPointerResult calibrate_us_pointer(std::span<const Eigen::Vector3d> tip_ref_mm,
                                     std::span<const Iso3> ref_marker,
                                     std::span<const Eigen::Vector2d> pixels,
                                     const UsPointerOptions& options) {
  std::vector<Eigen::Vector3d> pix(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) pix[i] << pixels[i], 0.0;
  return calibrate(tip_ref_mm, ref_marker, pix, 2, options);
}

UsPointerResult calibrate_us_pointer_volume(std::span<const Eigen::Vector3d> tip_ref_mm,
                                            std::span<const Iso3> ref_marker,
                                            std::span<const Eigen::Vector3d> voxels,
                                            const UsPointerOptions& options) {
  return calibrate(tip_ref_mm, ref_marker, voxels, 3, options);
}

Eigen::Vector3d us_pixel_to_image_mm(const UsPointerResult& cal, const Eigen::Vector3d& pixel) {
  return {cal.sx_mm_px * pixel(0), cal.sy_mm_px * cal.axial_factor * pixel(1),
          cal.sz_mm_px * pixel(2)};
}

Eigen::Vector3d us_pixel_to_ref_mm(const UsPointerResult& cal, const Iso3& ref_marker,
                                   const Eigen::Vector3d& pixel) {
  return ref_marker * (cal.marker_image * us_pixel_to_image_mm(cal, pixel));
}

UsPointerAccuracy evaluate_us_calibration(const UsPointerResult& cal,
                                          std::span<const Iso3> ref_marker,
                                          std::span<const Eigen::Vector3d> pixels,
                                          const std::optional<Eigen::Vector3d>& true_ref_mm) {
  UsPointerAccuracy acc;
  if (!cal.ok) {
    acc.error =
        "us_pointer evaluation: the calibration given is not a valid one (" + cal.error + ")";
    return acc;
  }
  if (ref_marker.size() != pixels.size()) {
    acc.error = "us_pointer evaluation: " + std::to_string(ref_marker.size()) +
                " probe poses but " + std::to_string(pixels.size()) +
                " pixels; give one of each per image of the target";
    return acc;
  }
  if (pixels.size() < 2) {
    acc.error =
        "us_pointer evaluation: image the fixed target from at least 2 probe poses "
        "(the report used 7)";
    return acc;
  }
  if (true_ref_mm && !true_ref_mm->allFinite()) {
    acc.error = "us_pointer evaluation: the true target position is not finite";
    return acc;
  }
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    if (!finite_iso(ref_marker[i]) || !pixels[i].allFinite()) {
      acc.error = "us_pointer evaluation: observation " + std::to_string(i) +
                  " has a non-finite probe pose or pixel";
      return acc;
    }
    acc.points_ref_mm.push_back(us_pixel_to_ref_mm(cal, ref_marker[i], pixels[i]));
  }
  const auto n = static_cast<double>(pixels.size());
  for (const Eigen::Vector3d& q : acc.points_ref_mm) acc.centroid_ref_mm += q;
  acc.centroid_ref_mm /= n;
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  double ss = 0.0;
  for (const Eigen::Vector3d& q : acc.points_ref_mm) {
    const Eigen::Vector3d d = q - acc.centroid_ref_mm;
    var += d.cwiseAbs2();
    ss += d.squaredNorm();
    acc.precision_mean_mm += d.norm();
  }
  acc.sd_axes_mm = (var / (n - 1.0)).cwiseSqrt();
  acc.precision_mean_mm /= n;
  acc.precision_rms_mm = std::sqrt(ss / n);
  if (true_ref_mm) {
    acc.has_truth = true;
    acc.mean_error_mm = acc.centroid_ref_mm - *true_ref_mm;
    acc.accuracy_mm = acc.mean_error_mm.norm();
    double st = 0.0;
    for (const Eigen::Vector3d& q : acc.points_ref_mm) st += (q - *true_ref_mm).squaredNorm();
    acc.accuracy_rms_mm = std::sqrt(st / n);
  }
  acc.ok = true;
  return acc;
}

}  // namespace sonoservo::host::calib
