#include "calib/robot_world.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

namespace sonoservo::host::calib {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Vector12d = Eigen::Matrix<double, 12, 1>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;

std::string format_deg(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

/// X exp(delta): rotation perturbed on the right, translation additively.
Iso3 perturb(const Iso3& t, const Eigen::Vector3d& w, const Eigen::Vector3d& v) {
  return make_iso(t.linear() * exp_so3(w), t.translation() + v);
}

Iso3 apply(const Iso3& t, const Vector12d& d, Eigen::Index block) {
  return perturb(t, d.segment<3>(6 * block), d.segment<3>(6 * block + 3));
}

/// Rotation vector of an orthonormal rotation (as the residuals are: products of rotations)
/// by its quaternion: log_so3 without the SVD projection, accurate near the identity.
Eigen::Vector3d log_rotation(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(r);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();
  return q.vec() * (2.0 * std::atan2(s, q.w()) / s);
}

Vector6d weighted(const Iso3& e, double sigma_rad, double sigma_mm) {
  Vector6d r;
  r.head<3>() = log_rotation(e.linear()) / sigma_rad;
  r.tail<3>() = e.translation() / sigma_mm;
  return r;
}

double cost_of(const Iso3& x, const Iso3& y, std::size_t n, const detail::PoseResidual& residual,
               double sigma_rad, double sigma_mm) {
  double c = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    c += weighted(residual(i, x, y), sigma_rad, sigma_mm).squaredNorm();
  return c;
}

/// J^T J and J^T r of the stacked residuals, pose by pose (fixed-size: no n-sized matrices).
/// Forward differences: a Jacobian error of O(h) only slows convergence; the minimum is where
/// the exactly evaluated gradient vanishes.
void normal_equations(const Iso3& x, const Iso3& y, std::size_t n,
                      const detail::PoseResidual& residual, double sigma_rad, double sigma_mm,
                      Matrix12d& jtj, Vector12d& g) {
  constexpr double kH = 1e-7;  // [rad] and [mm]
  std::array<Iso3, 12> xs;
  std::array<Iso3, 12> ys;
  for (int k = 0; k < 12; ++k) {
    Vector12d d = Vector12d::Zero();
    d(k) = kH;
    xs[static_cast<std::size_t>(k)] = apply(x, d, 0);
    ys[static_cast<std::size_t>(k)] = apply(y, d, 1);
  }
  jtj.setZero();
  g.setZero();
  for (std::size_t i = 0; i < n; ++i) {
    const Vector6d r0 = weighted(residual(i, x, y), sigma_rad, sigma_mm);
    Eigen::Matrix<double, 6, 12> j;
    for (std::size_t k = 0; k < 12; ++k) {
      j.col(static_cast<Eigen::Index>(k)) =
          (weighted(residual(i, xs[k], ys[k]), sigma_rad, sigma_mm) - r0) / kH;
    }
    jtj.noalias() += j.transpose() * j;
    g.noalias() += j.transpose() * r0;
  }
}

}  // namespace

namespace detail {

double axis_spread_deg(std::span<const Eigen::Matrix3d> rotations, double min_angle_rad,
                       std::size_t& used) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  used = 0;
  for (const Eigen::Matrix3d& r : rotations) {
    const Eigen::Vector3d w = log_so3(r);
    if (w.norm() < min_angle_rad) continue;
    const Eigen::Vector3d axis = w.normalized();
    scatter += axis * axis.transpose();
    ++used;
  }
  if (used < 2) return 0.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  const double l1 = eig.eigenvalues()(2);
  const double l2 = std::max(eig.eigenvalues()(1), 0.0);
  return 2.0 * std::atan(std::sqrt(l2 / l1)) / kDeg;
}

double refine_xy(Iso3& x, Iso3& y, std::size_t n, const PoseResidual& residual, double sigma_rad,
                 double sigma_mm, int max_iterations) {
  // Levenberg 1944 / Marquardt 1963 with Nielsen's damping update (Madsen, Nielsen & Tingleff,
  // "Methods for non-linear least squares problems", 2004, alg. 3.16).
  double cost = cost_of(x, y, n, residual, sigma_rad, sigma_mm);
  double lambda = -1.0;
  double nu = 2.0;
  Matrix12d jtj;
  Vector12d g;
  for (int iter = 0; iter < max_iterations; ++iter) {
    normal_equations(x, y, n, residual, sigma_rad, sigma_mm, jtj, g);
    if (lambda < 0.0) lambda = 1e-3 * jtj.diagonal().maxCoeff();
    bool accepted = false;
    for (int attempt = 0; attempt < 20 && !accepted; ++attempt) {
      Matrix12d lhs = jtj;
      lhs.diagonal().array() += lambda;
      const Vector12d step = -lhs.ldlt().solve(g);
      const Iso3 x_new = apply(x, step, 0);
      const Iso3 y_new = apply(y, step, 1);
      const double cost_new = cost_of(x_new, y_new, n, residual, sigma_rad, sigma_mm);
      const double predicted = step.dot(lambda * step - g);  // model decrease
      if (cost_new < cost && predicted > 0.0) {
        const double rho = (cost - cost_new) / predicted;
        lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
        nu = 2.0;
        const bool converged = step.norm() < 1e-10 || (cost - cost_new) < 1e-12 * cost;
        x = x_new;
        y = y_new;
        cost = cost_new;
        accepted = true;
        if (converged) return cost;
      } else {
        lambda *= nu;
        nu *= 2.0;
      }
    }
    if (!accepted) break;  // no step lowers the cost: at the minimum to machine precision
  }
  return cost;
}

}  // namespace detail

namespace {

/// Shah 2013, "Solving the robot-world/hand-eye calibration problem using the Kronecker
/// product", eqs. 12-16: vec(R_A R_X) = (I ⊗ R_A) vec(R_X), vec(R_Y R_B) = (R_B^T ⊗ I) vec(R_Y);
/// the null vector of the stacked [I ⊗ R_A, -(R_B^T ⊗ I)] gives both rotations up to scale.
void shah_closed_form(std::span<const Iso3> a, std::span<const Iso3> b, Iso3& x, Iso3& y) {
  const std::size_t n = a.size();
  const Eigen::Matrix3d eye = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 18, 18> ktk = Eigen::Matrix<double, 18, 18>::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix3d ra = a[i].linear();
    const Eigen::Matrix3d rb = b[i].linear();
    Eigen::Matrix<double, 9, 18> ki;
    for (Eigen::Index r = 0; r < 3; ++r) {
      for (Eigen::Index c = 0; c < 3; ++c) {
        ki.block<3, 3>(3 * r, 3 * c) = eye(r, c) * ra;       // I ⊗ R_A
        ki.block<3, 3>(3 * r, 9 + 3 * c) = -rb(c, r) * eye;  // -(R_B^T ⊗ I)
      }
    }
    ktk.noalias() += ki.transpose() * ki;
  }
  // The null vector of K is the eigenvector of K^T K with the smallest eigenvalue.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 18, 18>> eig(ktk);
  const Eigen::Matrix<double, 18, 1> v = eig.eigenvectors().col(0);
  Eigen::Matrix3d rx = Eigen::Map<const Eigen::Matrix3d>(v.data());
  Eigen::Matrix3d ry = Eigen::Map<const Eigen::Matrix3d>(v.data() + 9);
  const double det = rx.determinant();
  const double scale = (det < 0.0 ? -1.0 : 1.0) / std::cbrt(std::abs(det));
  rx = nearest_rotation(scale * rx);
  ry = nearest_rotation(scale * ry);
  // Translations: R_A t_X - t_Y = R_Y t_B - t_A, linear least squares (normal equations).
  Eigen::Matrix<double, 6, 6> mtm = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> mtr = Eigen::Matrix<double, 6, 1>::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Matrix<double, 3, 6> m;
    m.leftCols<3>() = a[i].linear();
    m.rightCols<3>() = -eye;
    mtm.noalias() += m.transpose() * m;
    mtr.noalias() += m.transpose() * (ry * b[i].translation() - a[i].translation());
  }
  const Eigen::Matrix<double, 6, 1> t = mtm.ldlt().solve(mtr);
  x = make_iso(rx, t.head<3>());
  y = make_iso(ry, t.tail<3>());
}

void fill_residuals(std::span<const Iso3> a, std::span<const Iso3> b, RobotWorldResult& res) {
  double sr = 0.0;
  double st = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Iso3 lhs = a[i] * res.x;
    const Iso3 rhs = res.y * b[i];
    sr += log_so3(lhs.linear().transpose() * rhs.linear()).squaredNorm();
    st += (lhs.translation() - rhs.translation()).squaredNorm();
  }
  const auto n = static_cast<double>(a.size());
  res.rotation_residual_deg = std::sqrt(sr / n) / kDeg;
  res.translation_residual_mm = std::sqrt(st / n);
}

}  // namespace

RobotWorldResult robot_world(std::span<const Iso3> a, std::span<const Iso3> b,
                             const RobotWorldOptions& options) {
  RobotWorldResult res;
  if (a.size() != b.size()) {
    res.error = "robot-world: " + std::to_string(a.size()) + " A poses but " +
                std::to_string(b.size()) + " B poses; give one B per A";
    return res;
  }
  if (a.size() < 3) {
    res.error = "robot-world: only " + std::to_string(a.size()) +
                " poses; record at least 3 (10 or more about different axes is better)";
    return res;
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].matrix().allFinite() || !b[i].matrix().allFinite()) {
      res.error = "robot-world: pose " + std::to_string(i) + " is not finite";
      return res;
    }
  }
  std::vector<Eigen::Matrix3d> motions;
  motions.reserve(a.size() * (a.size() - 1) / 2);
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = i + 1; j < a.size(); ++j) {
      motions.emplace_back(a[i].linear().transpose() * a[j].linear());
    }
  }
  std::size_t used = 0;
  res.axis_spread_deg = detail::axis_spread_deg(motions, options.min_motion_deg * kDeg, used);
  if (used < 2) {
    res.error =
        "robot-world: the robot barely rotates between poses (fewer than two motions "
        "over " +
        format_deg(options.min_motion_deg) +
        " deg); rotate the wrist by 10-30 deg about at least two different axes";
    return res;
  }
  if (res.axis_spread_deg < options.min_axis_spread_deg) {
    res.error = "robot-world: the rotation axes of the motions are all parallel (spread " +
                format_deg(res.axis_spread_deg) +
                " deg): rotate the wrist about at least two different axes";
    return res;
  }
  shah_closed_form(a, b, res.x, res.y);
  if (options.refine) {
    // Residual (Y B_i)^-1 (A_i X): the misfit expressed in the measured frame of B_i, so that
    // noise on B_i's position and rotation enters it without a lever arm.
    const detail::PoseResidual residual = [&](std::size_t i, const Iso3& x, const Iso3& y) {
      return Iso3((y * b[i]).inverse() * (a[i] * x));
    };
    detail::refine_xy(res.x, res.y, a.size(), residual, options.rotation_sigma_deg * kDeg,
                      options.translation_sigma_mm, options.max_iterations);
  }
  res.poses = a.size();
  fill_residuals(a, b, res);
  res.ok = res.x.matrix().allFinite() && res.y.matrix().allFinite();
  if (!res.ok) res.error = "robot-world: the solution is not finite (ill-conditioned poses)";
  return res;
}

RobotWorldResult marker_to_wrist(std::span<const Iso3> robot_wrist,
                                 std::span<const Iso3> image_marker,
                                 const RobotWorldOptions& options) {
  RobotWorldResult res = robot_world(robot_wrist, image_marker, options);
  if (!res.ok && res.error.rfind("robot-world: ", 0) == 0) {
    res.error = "marker-to-wrist: " + res.error.substr(13);
  }
  return res;
}

}  // namespace sonoservo::host::calib
