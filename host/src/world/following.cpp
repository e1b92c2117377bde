#include "world/following.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "bus/sim_bus.hpp"
#include "calib/registration.hpp"
#include "control/joint_controller.hpp"
#include "kinematics/factory.hpp"
#include "world/world_geometry.hpp"

namespace sonoservo::world {

namespace {

using Iso = Eigen::Isometry3d;

Iso pose(const fw::ToolPose& p) {
  Iso T = Iso::Identity();
  T.linear() = p.orientation.toRotationMatrix();
  T.translation() = p.position_mm;
  return T;
}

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

FollowingResult run_following(const fw::Board& board, const FollowingOptions& opt) {
  FollowingResult res;
  if (!board.has_sim) {
    res.error = "the board has no simulation parameters";
    return res;
  }
  if (board.port.enabled) {
    res.error = "probe following needs a robot without a port (the 5-DOF arm)";
    return res;
  }
  fw::KinematicsStorage storage;
  const fw::Kinematics* kin = fw::make_kinematics(board.kinematics, storage);
  if (kin == nullptr) {
    res.error = "the board's kinematics could not be built";
    return res;
  }
  fw::SimBus bus(board, board.home);
  std::string err;
  if (!bus.init(err)) {
    res.error = err;
    return res;
  }
  fw::JointController ctl(board, *kin, bus);
  std::int64_t now = 1'000'000'000;
  std::uint32_t req = 0;
  auto command = [&](protocol::CommandCode code) {
    protocol::Command c;
    c.request_id = ++req;
    c.code = code;
    return ctl.on_command(c, now).ok();
  };
  auto cycle = [&] {
    now += 1'000'000;
    bus.begin_cycle(now);
    ctl.step(now, 1e-3, now, false);
    bus.end_cycle(now);
    bus.advance(1'000'000);
  };
  auto wait_mode = [&](protocol::Mode m, int ms) {
    for (int i = 0; i < ms && ctl.mode() != m; ++i) cycle();
    return ctl.mode() == m;
  };
  // Power up, home, go to the workspace view pose over the phantom, follow.
  command(protocol::CommandCode::kStartup);
  bool ok = wait_mode(protocol::Mode::kIdle, 2000) && command(protocol::CommandCode::kHome);
  for (int i = 0; ok && i < 20; ++i) cycle();
  ok = ok && wait_mode(protocol::Mode::kIdle, 20000) &&
       command(protocol::CommandCode::kWorkspaceView);
  for (int i = 0; ok && i < 20; ++i) cycle();
  ok = ok && wait_mode(protocol::Mode::kIdle, 20000);
  if (!ok || !command(protocol::CommandCode::kFollow)) {
    res.error = "the simulated robot did not start following";
    return res;
  }
  auto true_q = [&] {
    fw::JointVector q = fw::JointVector::Zero();
    for (std::size_t i = 0; i < board.n_joints; ++i) {
      q[static_cast<Eigen::Index>(i)] = bus.plant().read(i).position;
    }
    return q;
  };

  // The set-up, built around the robot probe's start pose E0 (tool point = robot probe tip G).
  const Iso T_B_E0 = pose(kin->forward(true_q()));
  // T_FR: the freehand probe tip F faces the robot probe across the phantom: R = F + D·n_F.
  const Iso T_F_R = [&] {
    Iso T = Iso::Identity();
    T.translation() = Eigen::Vector3d(0.0, 0.0, opt.phantom_diameter_mm);
    T.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()).toRotationMatrix();
    return T;
  }();
  // Marker on the freehand probe's handle, 80 mm behind its tip and 30 mm aside.
  Iso T_F_M = Iso::Identity();
  T_F_M.translation() = Eigen::Vector3d(30.0, 0.0, -80.0);
  // Tracker on the end effector, 150 mm aside, looking at where the marker starts.
  const Iso T_B_F0 = T_B_E0 * T_F_R.inverse();
  const Eigen::Vector3d marker0 = (T_B_F0 * T_F_M).translation();
  const Eigen::Vector3d cam0 = T_B_E0 * Eigen::Vector3d(150.0, 0.0, -60.0);
  const Iso T_B_T0 = frame_with_z(cam0, marker0 - cam0);
  const Iso T_E_T = T_B_E0.inverse() * T_B_T0;
  const Iso T_E_G = Iso::Identity();  // the board's tool point is the probe tip
  const Iso T_T_R = T_E_T.inverse() * T_E_G;
  // What the calibrations say.
  const Eigen::Vector3d dir(0.6, -0.48, 0.64);
  const Iso T_E_T_est = perturb(T_E_T, opt.hand_eye_deg, opt.hand_eye_mm * dir);
  const Iso T_M_F_est = perturb(T_F_M.inverse(), 0.0, opt.us_calibration_mm * dir.reverse());
  const Iso T_T_R_est = perturb(T_T_R, 0.0, opt.mock_probe_mm * Eigen::Vector3d(0.0, 0.8, 0.6));
  const Iso T_EG_inv = T_T_R_est.inverse() * T_E_T_est.inverse();
  // Marker points (a square in the marker's xy plane).
  const double h = opt.marker_size_mm / 2.0;
  const std::array<Eigen::Vector3d, 4> pts = {Eigen::Vector3d(-h, -h, 0), Eigen::Vector3d(h, -h, 0),
                                              Eigen::Vector3d(h, h, 0), Eigen::Vector3d(-h, h, 0)};
  std::mt19937_64 rng(opt.seed);
  std::normal_distribution<double> noise(0.0, opt.tracker_point_rms_mm / std::sqrt(3.0));

  // The technician's scan: a figure of eight over the phantom, the robot probe's desired pose
  // R(t) = E0 moved in the plane across its axis; peak speed about speed_mm_s.
  const Eigen::Vector3d u = T_B_E0.linear().col(0);
  const Eigen::Vector3d v = T_B_E0.linear().col(1);
  const double w = opt.speed_mm_s / (opt.amplitude_mm * 1.12);
  auto desired = [&](double t) {
    Iso R = T_B_E0;
    R.translation() += opt.amplitude_mm * (std::sin(w * t) * u + 0.5 * std::sin(2.0 * w * t) * v);
    return R;
  };

  // Robot history for T_BE at the frame's time, and the probe-velocity estimate.
  const auto frame_ns = static_cast<std::int64_t>(std::llround(1e9 / opt.tracker_rate_hz));
  const auto latency_ns = static_cast<std::int64_t>(std::llround(opt.latency_s * 1e9));
  struct PendingGoal {
    std::int64_t due;
    protocol::Goal g;
  };
  std::vector<PendingGoal> pending;
  std::uint32_t goal_id = 0;
  const std::int64_t t0 = now;
  std::int64_t next_frame = now;
  Eigen::Vector3d last_goal = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();
  bool have_last = false;
  Eigen::Vector3d occl_start = Eigen::Vector3d::Zero();
  bool occl_marked = false;
  double sq = 0.0;
  double sum = 0.0;
  std::size_t n_err = 0;
  const auto steps = static_cast<std::int64_t>(opt.duration_s * 1000.0);
  res.log.reserve(static_cast<std::size_t>(steps / 10 + 1));
  for (std::int64_t k = 0; k < steps; ++k) {
    cycle();
    const double t = static_cast<double>(now - t0) * 1e-9;
    for (auto it = pending.begin(); it != pending.end();) {
      if (it->due <= now) {
        if (!ctl.on_goal(it->g, now).ok()) ++res.goals_refused;
        it = pending.erase(it);
      } else {
        ++it;
      }
    }
    const Iso R_des = desired(t);
    const Eigen::Vector3d actual = kin->forward(true_q()).position_mm;
    if (now >= next_frame) {
      next_frame += frame_ns;
      ++res.frames;
      // Truth at the frame.
      const Iso T_B_F = R_des * T_F_R.inverse();
      const Iso T_B_T = pose(kin->forward(true_q())) * T_E_T;
      const Iso T_T_M = T_B_T.inverse() * T_B_F * T_F_M;
      const Eigen::Vector3d m = T_T_M.translation();
      const bool occluded = t >= opt.occlude_from_s && t < opt.occlude_to_s;
      // Field of measurement (MicronTracker Hx40: about 120 × 120 × 90 mm around 40 cm … use a
      // generous cone): within 30° of the camera axis and 100–800 mm away.
      const bool in_fov =
          m.z() > 100.0 && m.z() < 800.0 &&
          std::hypot(m.x(), m.y()) < std::tan(30.0 * std::numbers::pi / 180.0) * m.z();
      const bool visible = in_fov && !occluded;
      res.visible_frames += visible ? 1U : 0U;
      protocol::Goal g;
      g.goal_id = ++goal_id;
      g.sample_time_ns = now;
      g.target_valid = visible;
      Eigen::Vector3d goal = actual;
      if (visible) {
        std::array<Eigen::Vector3d, 4> meas;
        for (std::size_t i = 0; i < pts.size(); ++i) {
          meas[i] = T_T_M * pts[i] + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        }
        const host::calib::RegistrationResult fit = host::calib::register_points(pts, meas);
        if (fit.ok) {
          // T_BE from the controller's measured joints (what the encoders say).
          const Iso T_BE = pose(kin->forward(ctl.q_measured()));
          const Iso T_GOAL = T_BE * T_E_T_est * fit.fixed_moving * T_M_F_est * T_F_R * T_EG_inv;
          // α-β filter on the goal (constant-velocity model): the tracker's orientation noise
          // reaches the goal through the marker-to-tip and phantom levers (≈ 185 mm here).
          const Eigen::Vector3d z = T_GOAL.translation();
          const double dt = 1.0 / opt.tracker_rate_hz;
          if (!have_last) {
            last_goal = z;
            vel.setZero();
          } else {
            const Eigen::Vector3d pred = last_goal + vel * dt;
            const Eigen::Vector3d r = z - pred;
            last_goal = pred + opt.filter_alpha * r;
            vel += (opt.filter_beta / dt) * r;
          }
          have_last = true;
          goal = last_goal;
          // Lead by the latency and the path's lag so the probe is where the freehand one is.
          if (opt.predict) goal += vel * (opt.latency_s + opt.lead_s);
        } else {
          g.target_valid = false;
        }
      } else {
        have_last = false;
        vel.setZero();
      }
      for (int i = 0; i < 3; ++i)
        g.position_mm[static_cast<std::size_t>(i)] = static_cast<float>(goal[i]);
      pending.push_back({now + latency_ns, g});
    }
    const bool occluded_now = t >= opt.occlude_from_s && t < opt.occlude_to_s;
    if (occluded_now && t >= opt.occlude_from_s + 0.5) {
      if (!occl_marked) {
        occl_start = actual;
        occl_marked = true;
      }
      res.moved_while_occluded_mm =
          std::max(res.moved_while_occluded_mm, (actual - occl_start).norm());
    }
    const double e = (actual - R_des.translation()).norm();
    // Statistics while the marker is seen (and 1 s after it comes back).
    const bool counted =
        t >= opt.settle_s &&
        !(opt.occlude_from_s >= 0.0 && t >= opt.occlude_from_s && t < opt.occlude_to_s + 1.0);
    if (counted) {
      sq += e * e;
      sum += e;
      ++n_err;
      res.max_mm = std::max(res.max_mm, e);
    }
    if (k % 10 == 0) res.log.push_back({t, R_des.translation(), actual, !occluded_now});
  }
  if (n_err > 0) {
    res.rms_mm = std::sqrt(sq / static_cast<double>(n_err));
    res.mean_mm = sum / static_cast<double>(n_err);
  }
  return res;
}

}  // namespace sonoservo::world
