#include "world/bmode_align.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace sonoservo::world {

namespace {

Eigen::Matrix2d rot2(double a) {
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return R;
}

}  // namespace

std::vector<BmodeWire> bmode_phantom_wires(const Eigen::Isometry3d& T_B_F0,
                                           const BmodeOptions& opt) {
  // Depths in the freehand image; the robot image sees them at 100 mm − depth.
  constexpr std::array<double, 9> kDepthMm = {30.0, 55.0, 40.0, 65.0, 35.0, 60.0, 45.0, 70.0, 50.0};
  const double tilt = opt.wire_tilt_deg * std::numbers::pi / 180.0;
  const Eigen::Vector3d dir = T_B_F0.linear() * Eigen::Vector3d(std::sin(tilt), std::cos(tilt), 0);
  std::vector<BmodeWire> wires;
  wires.reserve(kDepthMm.size());
  for (std::size_t i = 0; i < kDepthMm.size(); ++i) {
    const double x = -48.0 + 12.0 * static_cast<double>(i);
    wires.push_back({T_B_F0 * Eigen::Vector3d(x, 0.0, kDepthMm[i]), dir});
  }
  return wires;
}

std::vector<BmodeDot> simulate_bmode_dots(const std::vector<BmodeWire>& wires,
                                          const Eigen::Isometry3d& T_B_P, const BmodeOptions& opt,
                                          std::mt19937_64& rng) {
  std::normal_distribution<double> nx(0.0, opt.lateral_noise_mm);
  std::normal_distribution<double> nz(0.0, opt.axial_noise_mm);
  const Eigen::Isometry3d T_P_B = T_B_P.inverse();
  std::vector<BmodeDot> dots;
  for (const BmodeWire& w : wires) {
    const Eigen::Vector3d q0 = T_P_B * w.point_mm;
    const Eigen::Vector3d dq = T_P_B.linear() * w.direction;
    if (std::abs(dq.y()) < 1e-6) continue;  // the wire lies in the plane's direction
    const Eigen::Vector3d q = q0 - (q0.y() / dq.y()) * dq;
    if (std::abs(q.x()) > opt.half_width_mm || q.z() < 0.0 || q.z() > opt.depth_mm) continue;
    dots.emplace_back(q.x() + nx(rng), q.z() + nz(rng));
  }
  return dots;
}

std::vector<BmodeDot> predict_robot_dots(const std::vector<BmodeDot>& freehand,
                                         const Eigen::Isometry3d& T_F_R) {
  const Eigen::Isometry3d T_R_F = T_F_R.inverse();
  std::vector<BmodeDot> out;
  out.reserve(freehand.size());
  for (const BmodeDot& d : freehand) {
    const Eigen::Vector3d p = T_R_F * Eigen::Vector3d(d.x(), 0.0, d.y());
    out.emplace_back(p.x(), p.z());
  }
  return out;
}

BmodeAligner::Update BmodeAligner::update(const std::vector<BmodeDot>& robot,
                                          const std::vector<BmodeDot>& predicted,
                                          const Eigen::Vector3d& servo_error_mm, double dt_s,
                                          const Eigen::Matrix3d& R_goal_probe) {
  Update u;
  if (!std::isfinite(dt_s) || !(dt_s > 0.0) || !servo_error_mm.allFinite() ||
      !R_goal_probe.allFinite()) {
    return u;
  }
  // Matching: the robot dot nearest each predicted dot, moved first by the servo lag the
  // encoders show (a probe ahead by s sees the phantom behind by s), within the gate, and only
  // where the two are each other's nearest (so a robot dot is used once).
  const BmodeDot lag(servo_error_mm.x(), servo_error_mm.z());
  const auto nearest = [](const std::vector<BmodeDot>& set, const BmodeDot& p, double& d2) {
    std::size_t best = set.size();
    d2 = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < set.size(); ++j) {
      if (!set[j].allFinite()) continue;
      const double e = (set[j] - p).squaredNorm();
      if (e < d2) {
        d2 = e;
        best = j;
      }
    }
    return best;
  };
  std::vector<BmodeDot> expected;
  expected.reserve(predicted.size());
  for (const BmodeDot& p : predicted) {
    expected.push_back(p.allFinite() ? BmodeDot(p - lag) : p);
  }
  std::vector<BmodeDot> q;  // predicted (the desired robot frame)
  std::vector<BmodeDot> o;  // observed (the actual robot frame)
  const double gate2 = opt_.gate_mm * opt_.gate_mm;
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    if (!predicted[i].allFinite()) continue;
    double d2 = 0.0;
    const std::size_t j = nearest(robot, expected[i], d2);
    if (j == robot.size() || d2 > gate2) continue;
    double back = 0.0;
    if (nearest(expected, robot[j], back) != i) continue;
    q.push_back(predicted[i]);
    o.push_back(robot[j]);
  }
  u.pairs = q.size();
  if (q.empty() || q.size() < std::max<std::size_t>(opt_.min_pairs, 1)) return u;

  // 2-D rigid fit o ≈ R(θ)·q + t. The desired origin (q = 0) is at t in the actual image, so the
  // probe's error (actual − desired, in its own frame) is −t.
  const auto n = static_cast<double>(q.size());
  BmodeDot qm = BmodeDot::Zero();
  BmodeDot om = BmodeDot::Zero();
  for (std::size_t i = 0; i < q.size(); ++i) {
    qm += q[i];
    om += o[i];
  }
  qm /= n;
  om /= n;
  double spread2 = 0.0;
  double sin_sum = 0.0;
  double cos_sum = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const BmodeDot a = q[i] - qm;
    const BmodeDot b = o[i] - om;
    spread2 += a.squaredNorm();
    cos_sum += a.dot(b);
    sin_sum += a.x() * b.y() - a.y() * b.x();
  }
  double theta = 0.0;
  if (q.size() >= 2) {
    if (std::sqrt(spread2 / n) < opt_.min_spread_mm) return u;
    theta = std::atan2(sin_sum, cos_sum);
    if (std::abs(theta) > opt_.max_rotation_deg * std::numbers::pi / 180.0) return u;
  }
  const Eigen::Matrix2d R = rot2(theta);
  const BmodeDot t = om - R * qm;
  double res2 = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) res2 += (o[i] - (R * q[i] + t)).squaredNorm();
  if (std::sqrt(res2 / n) > opt_.max_residual_mm) return u;

  u.rotation_rad = theta;
  u.probe_error_mm = -t;
  u.bias_mm = u.probe_error_mm - lag;
  // goal − desired in the goal frame; the correction integrates its opposite.
  const Eigen::Vector3d b = R_goal_probe * Eigen::Vector3d(u.bias_mm.x(), 0.0, u.bias_mm.y());
  const double gain = opt_.time_constant_s > 0.0 ? std::min(1.0, dt_s / opt_.time_constant_s) : 1.0;
  c_ -= gain * b;
  const double len = c_.norm();
  if (len > opt_.max_correction_mm) c_ *= opt_.max_correction_mm / len;
  u.used = true;
  ++used_;
  return u;
}

}  // namespace sonoservo::world
