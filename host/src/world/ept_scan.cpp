#include "world/ept_scan.hpp"

#include <cmath>

#include "calib/ept.hpp"

namespace sonoservo::world {

namespace {
constexpr int kMinReadingsPerBin = 3;
}  // namespace

EptScan::EptScan(const EptOptions& opt, const Eigen::Vector3d& axis_u,
                 const Eigen::Vector3d& axis_v, const Eigen::Vector3d& origin_mm)
    : opt_(opt), u_(axis_u.normalized()), v_(axis_v.normalized()), origin_(origin_mm) {
  sum_.assign(2 * bins_per_axis(), 0.0);
  n_.assign(2 * bins_per_axis(), 0);
}

std::size_t EptScan::steps_per_axis() const {
  return static_cast<std::size_t>(std::llround(2.0 * opt_.range_mm / opt_.step_mm)) + 1;
}

std::size_t EptScan::bins_per_axis() const {
  return 2 * steps_per_axis() - 1;  // half a step wide
}

// Each axis is scanned there and back (2n steps).
double EptScan::duration_s() const {
  return static_cast<double>(4 * steps_per_axis()) * opt_.dwell_s;
}

Eigen::Vector3d EptScan::offset(double t_s) const {
  if (t_s < 0.0 || done(t_s)) return Eigen::Vector3d::Zero();
  const auto k = static_cast<std::size_t>(t_s / opt_.dwell_s);
  const std::size_t n = steps_per_axis();
  const std::size_t j = k % (2 * n);
  const std::size_t i = j < n ? j : 2 * n - 1 - j;
  const double d = -opt_.range_mm + static_cast<double>(i) * opt_.step_mm;
  return (k < 2 * n ? u_ : v_) * d;
}

void EptScan::add_reading(double t_s, double energy, const Eigen::Vector3d& tip_mm) {
  if (t_s < 0.0 || done(t_s) || !std::isfinite(energy) || !tip_mm.allFinite()) return;
  const auto k = static_cast<std::size_t>(t_s / opt_.dwell_s);
  const std::size_t axis = k < 2 * steps_per_axis() ? 0 : 1;
  // Binned where the probe was (its encoders), not where it was sent: lag and the goal's jitter
  // then do not shift the profile.
  const double along = (tip_mm - origin_).dot(axis == 0 ? u_ : v_);
  const double half = 0.5 * opt_.step_mm;
  const long b = std::lround((along + opt_.range_mm) / half);
  if (b < 0 || b >= static_cast<long>(bins_per_axis())) return;
  const std::size_t s = axis * bins_per_axis() + static_cast<std::size_t>(b);
  sum_[s] += energy;
  ++n_[s];
}

void EptScan::add_goal(const Eigen::Vector3d& goal_mm) {
  if (!goal_mm.allFinite()) return;
  goal_sum_ += goal_mm;
  goals_ += 1.0;
}

EptScan::Result EptScan::result() const {
  Result r;
  const std::size_t n = bins_per_axis();
  const double half = 0.5 * opt_.step_mm;
  double peaks[2] = {0.0, 0.0};
  for (std::size_t axis = 0; axis < 2; ++axis) {
    std::vector<double> pos;
    std::vector<double> val;
    pos.reserve(n);
    val.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t s = axis * n + i;
      if (n_[s] < kMinReadingsPerBin) continue;
      pos.push_back(-opt_.range_mm + static_cast<double>(i) * half);
      val.push_back(sum_[s] / n_[s]);
    }
    const host::calib::PeakResult p =
        host::calib::find_peak(pos, val, host::calib::PeakFit::kGaussian, n);
    if (!p.ok) {
      r.error = std::string(axis == 0 ? "first" : "second") + " axis: " + p.error;
      return r;
    }
    peaks[axis] = p.peak_position_mm;
  }
  // Peaks relative to the origin → relative to the mean goal.
  const Eigen::Vector3d drift =
      goals_ > 0.0 ? Eigen::Vector3d(goal_sum_ / goals_ - origin_) : Eigen::Vector3d::Zero();
  peaks[0] -= drift.dot(u_);
  peaks[1] -= drift.dot(v_);
  r.ok = true;
  r.peak_u_mm = peaks[0];
  r.peak_v_mm = peaks[1];
  r.correction_mm = peaks[0] * u_ + peaks[1] * v_;
  return r;
}

double received_energy(const Eigen::Isometry3d& T_B_F, const Eigen::Vector3d& probe_tip_mm,
                       const BeamOptions& beam, std::mt19937_64& rng) {
  const Eigen::Vector3d axis = T_B_F.linear().col(2);
  const Eigen::Vector3d r = probe_tip_mm - T_B_F.translation();
  const double d2 = (r - r.dot(axis) * axis).squaredNorm();
  std::normal_distribution<double> noise(0.0, beam.rel_noise);
  return beam.peak * std::exp(-d2 / (2.0 * beam.sigma_mm * beam.sigma_mm)) * (1.0 + noise(rng));
}

}  // namespace sonoservo::world
