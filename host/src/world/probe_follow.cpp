#include "world/probe_follow.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "calib/frame_graph.hpp"
#include "calib/registration.hpp"
#include "world/world_geometry.hpp"

namespace sonoservo::world {

namespace {

// A frame at `origin` whose z axis is `z` (x chosen across it).
Iso frame_with_z(const Eigen::Vector3d& origin, const Eigen::Vector3d& z) {
  const Eigen::Vector3d zz = z.normalized();
  Eigen::Vector3d x = std::abs(zz.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  x = (x - x.dot(zz) * zz).normalized();
  Iso T = Iso::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = zz.cross(x);
  T.linear().col(2) = zz;
  T.translation() = origin;
  return T;
}

}  // namespace

FollowChain follow_chain(const Iso& T_E_T, const Iso& T_M_F, const Iso& T_F_R, const Iso& T_T_R) {
  FollowChain c;
  c.T_E_T = T_E_T;
  const Iso T_E_G = T_E_T * T_T_R;  // T_EG: the end effector relative to the probe it holds
  c.T_M_G = T_M_F * T_F_R * T_E_G.inverse();
  c.T_F_R = T_F_R;
  return c;
}

bool follow_chain_from_graph(const host::calib::FrameGraph& g, FollowChain& out,
                             std::string& error) {
  const auto need = [&](const char* to, const char* from, Iso& T) {
    const host::calib::FrameLookup r = g.lookup(to, from);
    if (!r.ok) {
      error = r.error;
      return false;
    }
    T = r.to_from;
    return true;
  };
  Iso T_E_T;
  Iso T_M_F;
  Iso T_F_R;
  Iso T_T_R;
  if (!need("EndEffector", "Tracker", T_E_T) || !need("FreehandMarker", "FreehandProbe", T_M_F) ||
      !need("FreehandProbe", "RobotProbeGoal", T_F_R) || !need("Tracker", "RobotProbe", T_T_R)) {
    return false;
  }
  out = follow_chain(T_E_T, T_M_F, T_F_R, T_T_R);
  return true;
}

Iso goal_pose(const Iso& T_B_E, const FollowChain& chain, const Iso& T_T_M) {
  return T_B_E * chain.T_E_T * T_T_M * chain.T_M_G;
}

Eigen::Vector3d GoalFilter::update(const Eigen::Vector3d& z, double dt_s) {
  if (!primed_ || !(dt_s > 0.0)) {
    x_ = z;
    v_.setZero();
    primed_ = true;
  } else {
    const Eigen::Vector3d pred = x_ + v_ * dt_s;
    const Eigen::Vector3d r = z - pred;
    x_ = pred + a_ * r;
    v_ += (b_ / std::max(dt_s, min_dt_)) * r;
    const double speed = v_.norm();
    if (speed > max_speed_) v_ *= max_speed_ / speed;
  }
  return x_ + v_ * lead_;
}

Eigen::Vector3d limit_step(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double max_mm) {
  const Eigen::Vector3d d = to - from;
  const double n = d.norm();
  return n <= max_mm || !(n > 0.0) ? to : Eigen::Vector3d(from + d * (max_mm / n));
}

Iso FollowingScene::desired(double t_s) const {
  Iso R = T_B_E0;
  R.translation() +=
      amplitude_mm * (std::sin(w_rad_s * t_s) * u + 0.5 * std::sin(2.0 * w_rad_s * t_s) * v);
  return R;
}

Iso FollowingScene::marker_in_tracker(const Iso& T_B_E, double t_s) const {
  const Iso T_B_F = desired(t_s) * T_F_R.inverse();
  return (T_B_E * T_E_T).inverse() * T_B_F * T_F_M;
}

bool FollowingScene::in_view(const Iso& T_T_M) {
  // Field of measurement (MicronTracker Hx40: about 120 × 120 × 90 mm around 40 cm; a generous
  // cone here): within 30° of the camera axis and 100–800 mm away.
  const Eigen::Vector3d m = T_T_M.translation();
  return m.z() > 100.0 && m.z() < 800.0 &&
         std::hypot(m.x(), m.y()) < std::tan(30.0 * std::numbers::pi / 180.0) * m.z();
}

FollowingScene make_following_scene(const Iso& T_B_E0, const FollowingOptions& opt) {
  FollowingScene s;
  s.T_B_E0 = T_B_E0;
  // The freehand probe tip F faces the robot probe across the phantom: R = F + D·n_F.
  s.T_F_R.translation() = Eigen::Vector3d(0.0, 0.0, opt.phantom_diameter_mm);
  s.T_F_R.linear() =
      Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  // Marker on the freehand probe's handle, 80 mm behind its tip and 30 mm aside.
  s.T_F_M.translation() = Eigen::Vector3d(30.0, 0.0, -80.0);
  // Tracker on the end effector, 150 mm aside, looking at where the marker starts.
  const Iso T_B_F0 = T_B_E0 * s.T_F_R.inverse();
  const Eigen::Vector3d marker0 = (T_B_F0 * s.T_F_M).translation();
  const Eigen::Vector3d cam0 = T_B_E0 * Eigen::Vector3d(150.0, 0.0, -60.0);
  s.T_E_T = T_B_E0.inverse() * frame_with_z(cam0, marker0 - cam0);
  s.T_T_R = s.T_E_T.inverse();  // the board's tool point is the probe tip: T_EG = identity
  // The technician's scan: a figure of eight in the plane across the robot probe's axis, peak
  // speed about speed_mm_s.
  s.u = T_B_E0.linear().col(0);
  s.v = T_B_E0.linear().col(1);
  s.amplitude_mm = opt.amplitude_mm;
  s.w_rad_s = opt.speed_mm_s / (opt.amplitude_mm * 1.12);
  const double h = opt.marker_size_mm / 2.0;
  s.marker_points = {Eigen::Vector3d(-h, -h, 0), Eigen::Vector3d(h, -h, 0),
                     Eigen::Vector3d(h, h, 0), Eigen::Vector3d(-h, h, 0)};
  return s;
}

FollowingCalibration estimated_calibration(const FollowingScene& scene,
                                           const FollowingOptions& opt) {
  const Eigen::Vector3d dir(0.6, -0.48, 0.64);
  FollowingCalibration c;
  c.T_E_T = perturb(scene.T_E_T, opt.hand_eye_deg, opt.hand_eye_mm * dir);
  c.T_M_F = perturb(scene.T_F_M.inverse(), 0.0, opt.us_calibration_mm * dir.reverse());
  c.T_F_R = scene.T_F_R;  // the phantom's design
  c.T_T_R = perturb(scene.T_T_R, 0.0, opt.mock_probe_mm * Eigen::Vector3d(0.0, 0.8, 0.6));
  return c;
}

bool measure_marker(const FollowingScene& scene, const Iso& T_T_M, double point_rms_mm,
                    std::mt19937_64& rng, Iso& measured) {
  std::normal_distribution<double> noise(0.0, point_rms_mm / std::sqrt(3.0));
  std::array<Eigen::Vector3d, 4> meas;
  for (std::size_t i = 0; i < meas.size(); ++i) {
    meas[i] = T_T_M * scene.marker_points[i] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  const host::calib::RegistrationResult fit =
      host::calib::register_points(scene.marker_points, meas);
  if (!fit.ok) return false;
  measured = fit.fixed_moving;
  return true;
}

}  // namespace sonoservo::world
