#include "calib/hand_eye.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "calib/robot_world.hpp"

namespace sonoservo::host::calib {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

/// Angle [rad] between two rotations, accurate near zero (acos is not: ~1e-8 rad floor).
double angle_between(const Eigen::Matrix3d& ra, const Eigen::Matrix3d& rb) {
  return log_so3(ra.transpose() * rb).norm();
}

std::string format_deg(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

/// One relative motion: A X = X B.
struct Motion {
  Iso3 a;
  Iso3 b;
};

std::vector<Motion> build_motions(std::span<const Iso3> bg, std::span<const Iso3> ct,
                                  MotionPairs pairs, double min_angle_rad) {
  std::vector<Motion> out;
  const std::size_t n = bg.size();
  const auto add = [&](std::size_t i, std::size_t j) {
    Motion m{bg[i].inverse() * bg[j], ct[i] * ct[j].inverse()};
    if (rotation_distance(Eigen::Matrix3d::Identity(), m.a.linear()) >= min_angle_rad) {
      out.push_back(m);
    }
  };
  if (pairs == MotionPairs::kConsecutive) {
    for (std::size_t i = 0; i + 1 < n; ++i) add(i, i + 1);
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j) add(i, j);
    }
  }
  return out;
}

/// Unit quaternion of a rotation with a non-negative scalar part.
Eigen::Quaterniond positive_quaternion(const Eigen::Matrix3d& r) {
  Eigen::Quaterniond q(nearest_rotation(r));
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

/// Translation by least squares from (R_A - I) t_X = R_X t_B - t_A (Tsai & Lenz 1989, eq. 17).
Eigen::Vector3d solve_translation(const std::vector<Motion>& motions, const Eigen::Matrix3d& rx) {
  Eigen::Matrix3d mtm = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mtr = Eigen::Vector3d::Zero();
  for (const Motion& mo : motions) {
    const Eigen::Matrix3d m = mo.a.linear() - Eigen::Matrix3d::Identity();
    mtm.noalias() += m.transpose() * m;
    mtr.noalias() += m.transpose() * (rx * mo.b.translation() - mo.a.translation());
  }
  return mtm.ldlt().solve(mtr);
}

/// Tsai & Lenz 1989, "A new technique for fully autonomous and efficient 3D robotics hand/eye
/// calibration", eqs. 12-15: skew(P_A + P_B) P' = P_B - P_A with P = 2 sin(θ/2) axis and
/// P' = tan(φ/2) u the Gibbs vector of R_X.
Iso3 tsai_lenz(const std::vector<Motion>& motions) {
  Eigen::Matrix3d mtm = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mtr = Eigen::Vector3d::Zero();
  for (const Motion& mo : motions) {
    const Eigen::Vector3d pa = 2.0 * positive_quaternion(mo.a.linear()).vec();
    const Eigen::Vector3d pb = 2.0 * positive_quaternion(mo.b.linear()).vec();
    const Eigen::Matrix3d m = skew(pa + pb);
    mtm.noalias() += m.transpose() * m;
    mtr.noalias() += m.transpose() * (pb - pa);
  }
  const Eigen::Vector3d g = mtm.ldlt().solve(mtr);
  const double gn = g.norm();
  const Eigen::Matrix3d rx =
      gn < 1e-15 ? Eigen::Matrix3d::Identity() : exp_so3(2.0 * std::atan(gn) * g / gn);
  return make_iso(rx, solve_translation(motions, rx));
}

/// Park & Martin 1994, "Robot sensor calibration: solving AX = XB on the Euclidean group",
/// eq. 14: log R_A = R_X log R_B, solved by R_X = (M^T M)^-1/2 M^T with M = sum β α^T, i.e. the
/// polar factor of sum α β^T (computed by SVD, det = +1).
Iso3 park_martin(const std::vector<Motion>& motions) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const Motion& mo : motions) {
    m += log_so3(mo.a.linear()) * log_so3(mo.b.linear()).transpose();
  }
  const Eigen::Matrix3d rx = nearest_rotation(m);
  return make_iso(rx, solve_translation(motions, rx));
}

/// Daniilidis 1999, "Hand-eye calibration using dual quaternions", eqs. 31-35: each motion
/// gives [a-b, [a+b]x, 0, 0; a'-b', [a'+b']x, a-b, [a+b]x] (q, q') = 0 for X's dual quaternion
/// (q, q' = t q / 2); the solution lies in the span of the two smallest singular vectors, fixed
/// by |q| = 1 and q·q' = 0.
/// Translations are scaled to unit RMS first: in mm the dual-part rows outweigh the rotation rows
/// by ~10^4 and the two null vectors are no longer separated from the third under noise.
Iso3 daniilidis(const std::vector<Motion>& motions) {
  double sum_t2 = 0.0;
  for (const Motion& mo : motions) {
    sum_t2 += mo.a.translation().squaredNorm() + mo.b.translation().squaredNorm();
  }
  const double scale_mm =
      std::max(std::sqrt(sum_t2 / (2.0 * static_cast<double>(motions.size()))), 1e-9);
  Eigen::Matrix<double, 8, 8> tt = Eigen::Matrix<double, 8, 8>::Zero();
  for (const Motion& mo : motions) {
    const Eigen::Quaterniond qa = positive_quaternion(mo.a.linear());
    const Eigen::Quaterniond qb = positive_quaternion(mo.b.linear());
    const Eigen::Vector3d sa = mo.a.translation() / scale_mm;
    const Eigen::Vector3d sb = mo.b.translation() / scale_mm;
    const Eigen::Quaterniond ta(0.0, sa.x(), sa.y(), sa.z());
    const Eigen::Quaterniond tb(0.0, sb.x(), sb.y(), sb.z());
    const Eigen::Vector3d a = qa.vec();
    const Eigen::Vector3d b = qb.vec();
    const Eigen::Vector3d ad = 0.5 * (ta * qa).vec();
    const Eigen::Vector3d bd = 0.5 * (tb * qb).vec();
    Eigen::Matrix<double, 6, 8> t = Eigen::Matrix<double, 6, 8>::Zero();
    t.block<3, 1>(0, 0) = a - b;
    t.block<3, 3>(0, 1) = skew(a + b);
    t.block<3, 1>(3, 0) = ad - bd;
    t.block<3, 3>(3, 1) = skew(ad + bd);
    t.block<3, 1>(3, 4) = a - b;
    t.block<3, 3>(3, 5) = skew(a + b);
    tt += t.transpose() * t;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 8, 8>> eig(tt);
  const Eigen::Matrix<double, 8, 1> v1 = eig.eigenvectors().col(0);
  const Eigen::Matrix<double, 8, 1> v2 = eig.eigenvectors().col(1);
  const Eigen::Vector4d u1 = v1.head<4>();
  const Eigen::Vector4d w1 = v1.tail<4>();
  const Eigen::Vector4d u2 = v2.head<4>();
  const Eigen::Vector4d w2 = v2.tail<4>();
  // q = l1 v1 + l2 v2, s = l1 / l2: s^2 u1·w1 + s (u1·w2 + u2·w1) + u2·w2 = 0 (eq. 34). The
  // null space always holds the spurious (0, q) besides (q, q'); of the two roots take the one
  // whose unit 8-vector s v1 + v2 has the larger real part |s u1 + u2|^2 / (1 + s^2). (Eq. 35
  // compares |s u1 + u2|^2 unnormalised, which picks the spurious root when it lies at large s.)
  const double qa = u1.dot(w1);
  const double qb = u1.dot(w2) + u2.dot(w1);
  const double qc = u2.dot(w2);
  const auto real_fraction = [&](double s) { return (s * u1 + u2).squaredNorm() / (1.0 + s * s); };
  std::array<double, 2> roots{};
  std::size_t n_roots = 0;
  if (std::abs(qa) > 1e-12 * (std::abs(qb) + std::abs(qc))) {
    const double disc = std::sqrt(std::max(qb * qb - 4.0 * qa * qc, 0.0));
    // Numerically stable pair (Press et al., Numerical Recipes, §5.6).
    const double qq = -0.5 * (qb + (qb < 0.0 ? -disc : disc));
    roots[n_roots++] = qq / qa;
    if (std::abs(qq) > 0.0) roots[n_roots++] = qc / qq;
  } else if (std::abs(qb) > 0.0) {
    roots[n_roots++] = -qc / qb;  // the other root is s = infinity: q = v1
  }
  Eigen::Matrix<double, 8, 1> q = v1 / std::max(u1.norm(), 1e-300);
  double best = u1.squaredNorm();
  for (std::size_t k = 0; k < n_roots; ++k) {
    const double f = real_fraction(roots[k]);
    if (f > best) {
      best = f;
      const double l2 = 1.0 / (roots[k] * u1 + u2).norm();
      q = roots[k] * l2 * v1 + l2 * v2;
    }
  }
  Eigen::Quaterniond qr(q(0), q(1), q(2), q(3));
  const Eigen::Quaterniond qd(q(4), q(5), q(6), q(7));
  const double nq = qr.norm();
  qr.coeffs() /= nq;
  const Eigen::Vector3d t = 2.0 * (Eigen::Quaterniond(qd.coeffs() / nq) * qr.conjugate()).vec();
  return make_iso(qr.toRotationMatrix(), scale_mm * t);
}

void motion_residuals(const std::vector<Motion>& motions, const Iso3& x, double& rot_rms_rad,
                      double& trans_rms_mm) {
  double sr = 0.0;
  double st = 0.0;
  for (const Motion& mo : motions) {
    const Iso3 lhs = mo.a * x;
    const Iso3 rhs = x * mo.b;
    sr += std::pow(angle_between(lhs.linear(), rhs.linear()), 2);
    st += (lhs.translation() - rhs.translation()).squaredNorm();
  }
  const auto n = static_cast<double>(motions.size());
  rot_rms_rad = std::sqrt(sr / n);
  trans_rms_mm = std::sqrt(st / n);
}

/// Chordal mean of the predicted target poses T_base_target[i] = A_i X B_i.
Iso3 mean_target(const Iso3& x, std::span<const Iso3> bg, std::span<const Iso3> ct) {
  Eigen::Matrix3d rsum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d tsum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < bg.size(); ++i) {
    const Iso3 p = bg[i] * x * ct[i];
    rsum += p.linear();
    tsum += p.translation();
  }
  return make_iso(nearest_rotation(rsum), tsum / static_cast<double>(bg.size()));
}

}  // namespace

const char* hand_eye_method_name(HandEyeMethod method) {
  switch (method) {
    case HandEyeMethod::kTsaiLenz:
      return "tsai-lenz";
    case HandEyeMethod::kParkMartin:
      return "park-martin";
    case HandEyeMethod::kDaniilidis:
      return "daniilidis";
    case HandEyeMethod::kRefined:
      return "refined";
  }
  return "unknown";
}

HandEyeResult hand_eye(std::span<const Iso3> base_gripper, std::span<const Iso3> camera_target,
                       HandEyeMethod method, const HandEyeOptions& options) {
  HandEyeResult res;
  res.method = method;
  if (base_gripper.size() != camera_target.size()) {
    res.error = "hand-eye: " + std::to_string(base_gripper.size()) + " robot poses but " +
                std::to_string(camera_target.size()) +
                " tracker poses; record one tracker pose per robot pose";
    return res;
  }
  if (base_gripper.size() < 3) {
    res.error = "hand-eye: only " + std::to_string(base_gripper.size()) +
                " poses; record at least 3 (10 or more about different axes is better)";
    return res;
  }
  for (std::size_t i = 0; i < base_gripper.size(); ++i) {
    if (!base_gripper[i].matrix().allFinite() || !camera_target[i].matrix().allFinite()) {
      res.error = "hand-eye: pose " + std::to_string(i) + " is not finite";
      return res;
    }
  }
  const std::vector<Motion> motions =
      build_motions(base_gripper, camera_target, options.pairs, options.min_motion_deg * kDeg);
  std::vector<Eigen::Matrix3d> rotations;
  rotations.reserve(motions.size());
  for (const Motion& mo : motions) rotations.emplace_back(mo.a.linear());
  std::size_t used = 0;
  res.axis_spread_deg = detail::axis_spread_deg(rotations, 0.0, used);
  res.motions = motions.size();
  if (motions.size() < 2) {
    res.error = "hand-eye: the gripper barely rotates between poses (" +
                std::to_string(motions.size()) + " motions over " +
                format_deg(options.min_motion_deg) +
                " deg); rotate it by 10-30 deg about at least two different axes";
    return res;
  }
  if (res.axis_spread_deg < options.min_axis_spread_deg) {
    res.error = "hand-eye: the rotation axes of the motions are all parallel (spread " +
                format_deg(res.axis_spread_deg) +
                " deg): rotate the gripper about at least two different axes";
    return res;
  }

  const double sr = options.rotation_sigma_deg * kDeg;
  const double st = options.translation_sigma_mm;
  switch (method) {
    case HandEyeMethod::kTsaiLenz:
      res.x = tsai_lenz(motions);
      break;
    case HandEyeMethod::kParkMartin:
      res.x = park_martin(motions);
      break;
    case HandEyeMethod::kDaniilidis:
      res.x = daniilidis(motions);
      break;
    case HandEyeMethod::kRefined: {
      // Initial guess: the closed form whose motions fit best (weighted like the refinement).
      double best = std::numeric_limits<double>::infinity();
      for (const Iso3& cand : {tsai_lenz(motions), park_martin(motions), daniilidis(motions)}) {
        double r = 0.0;
        double t = 0.0;
        motion_residuals(motions, cand, r, t);
        const double cost = (r / sr) * (r / sr) + (t / st) * (t / st);
        if (cand.matrix().allFinite() && cost < best) {
          best = cost;
          res.x = cand;
        }
      }
      Iso3 y = mean_target(res.x, base_gripper, camera_target);
      const detail::PoseResidual residual = [&](std::size_t i, const Iso3& x, const Iso3& yy) {
        return Iso3(yy.inverse() * base_gripper[i] * x * camera_target[i]);
      };
      detail::refine_xy(res.x, y, base_gripper.size(), residual, sr, st, options.max_iterations);
      break;
    }
  }
  if (!res.x.matrix().allFinite()) {
    res.error = "hand-eye: the solution is not finite (ill-conditioned poses)";
    return res;
  }
  double r = 0.0;
  double t = 0.0;
  motion_residuals(motions, res.x, r, t);
  res.rotation_residual_deg = r / kDeg;
  res.translation_residual_mm = t;
  res.ok = true;
  return res;
}

HandEyeResult hand_eye_eye_to_hand(std::span<const Iso3> base_gripper,
                                   std::span<const Iso3> tracker_marker, HandEyeMethod method,
                                   const HandEyeOptions& options) {
  std::vector<Iso3> gripper_base;
  gripper_base.reserve(base_gripper.size());
  for (const Iso3& t : base_gripper) gripper_base.push_back(t.inverse());
  return hand_eye(gripper_base, tracker_marker, method, options);
}

HandEyeSpread hand_eye_spread(const Iso3& x, std::span<const Iso3> base_gripper,
                              std::span<const Iso3> camera_target) {
  HandEyeSpread s;
  if (base_gripper.size() != camera_target.size() || base_gripper.empty()) {
    s.error = "hand-eye spread: need the same non-zero number of robot and tracker poses (got " +
              std::to_string(base_gripper.size()) + " and " + std::to_string(camera_target.size()) +
              ")";
    return s;
  }
  s.mean_base_target = mean_target(x, base_gripper, camera_target);
  const auto n = static_cast<double>(base_gripper.size());
  double sum_d = 0.0;
  double sum_d2 = 0.0;
  double sum_r2 = 0.0;
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < base_gripper.size(); ++i) {
    const Iso3 p = base_gripper[i] * x * camera_target[i];
    const Eigen::Vector3d d = p.translation() - s.mean_base_target.translation();
    const double rot = angle_between(p.linear(), s.mean_base_target.linear()) / kDeg;
    sum_d += d.norm();
    sum_d2 += d.squaredNorm();
    var += d.cwiseAbs2();
    sum_r2 += rot * rot;
    s.position_max_mm = std::max(s.position_max_mm, d.norm());
    s.rotation_max_deg = std::max(s.rotation_max_deg, rot);
  }
  s.position_mean_mm = sum_d / n;
  s.position_rms_mm = std::sqrt(sum_d2 / n);
  s.position_std_mm =
      n > 1.0 ? Eigen::Vector3d((var / (n - 1.0)).cwiseSqrt()) : Eigen::Vector3d::Zero();
  s.rotation_rms_deg = std::sqrt(sum_r2 / n);
  s.ok = s.mean_base_target.matrix().allFinite();
  if (!s.ok) s.error = "hand-eye spread: the predicted target poses are not finite";
  return s;
}

}  // namespace sonoservo::host::calib
