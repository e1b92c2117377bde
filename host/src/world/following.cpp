#include "world/following.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "bus/sim_bus.hpp"
#include "control/joint_controller.hpp"
#include "kinematics/factory.hpp"
#include "world/ept_follow.hpp"

namespace sonoservo::world {

namespace {

Iso pose(const fw::ToolPose& p) {
  return iso_of(p.position_mm, p.orientation);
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

  // The set-up around the robot probe's start pose, and what the calibrations say of it.
  const FollowingScene scene = make_following_scene(pose(kin->forward(true_q())), opt);
  const FollowingCalibration cal = estimated_calibration(scene, opt);
  const FollowChain chain = follow_chain(cal.T_E_T, cal.T_M_F, cal.T_F_R, cal.T_T_R);
  GoalFilter filter(opt.filter_alpha, opt.filter_beta,
                    opt.predict ? opt.latency_s + opt.lead_s : 0.0);
  std::mt19937_64 rng(opt.seed);
  std::mt19937_64 beam_rng(opt.seed ^ 0xE97ULL);

  // EPT: the technician holds the probe still at ept_at_s (the scan pattern's clock τ pauses),
  // and the follower has to see it, as in real time (world/ept_follow.hpp): the hold lasts the
  // still window, the time to see it, the scan and a margin.
  EptFollowOptions ept_opt;
  ept_opt.scan = opt.ept_scan;
  EptFollower ept(ept_opt);
  const double ept_len_s = opt.ept ? EptScan(opt.ept_scan, Eigen::Vector3d::UnitX(),
                                             Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero())
                                         .duration_s()
                                   : 0.0;
  const double ept_hold_s = opt.ept ? 2.0 * ept_opt.still_window_s + ept_len_s + 1.0 : 0.0;
  res.ept_duration_s = ept_hold_s;
  const auto in_hold = [&](double t) {
    return opt.ept && t >= opt.ept_at_s && t < opt.ept_at_s + ept_hold_s;
  };
  const auto scan_clock = [&](double t) {
    if (!opt.ept || t < opt.ept_at_s) return t;
    return in_hold(t) ? opt.ept_at_s : t - ept_hold_s;
  };
  const auto scanning = [&] { return ept.phase() == EptFollower::Phase::kScanning; };
  double scan_end_s = -1e300;  // when the last scan ended (done or abandoned)

  // B-mode alignment: the phantom's wires, laid out around the freehand probe's start pose; both
  // probes image them at the image rate (taken together, with the encoders).
  const bool bmode_on = opt.bmode && opt.bmode_align.image_rate_hz > 0.0;
  const std::vector<BmodeWire> wires =
      bmode_on ? bmode_phantom_wires(scene.desired(0.0) * scene.T_F_R.inverse(), opt.bmode_align)
               : std::vector<BmodeWire>{};
  BmodeAligner aligner(opt.bmode_align);
  std::mt19937_64 image_rng(opt.seed ^ 0xB30DEULL);
  const double image_dt_s = bmode_on ? 1.0 / opt.bmode_align.image_rate_hz : 1.0;
  const auto image_ns = static_cast<std::int64_t>(std::llround(1e9 * image_dt_s));
  std::int64_t next_image = now;
  double dots_sum = 0.0;
  // The reference for the servo error: where the follower's last valid frame puts the robot
  // probe, corrections included but without the goal's lead (the lead makes up the path's lag on
  // purpose: it is not a bias), brought forward to the image's time by the filtered velocity.
  // And that frame's goal orientation (the goal frame).
  const double lead_total_s = opt.predict ? opt.latency_s + opt.lead_s : 0.0;
  BmodeReference ref;
  Eigen::Vector3d bias_sum = Eigen::Vector3d::Zero();

  // Robot history for T_BE at the frame's time, and the probe-velocity estimate.
  const auto frame_ns = static_cast<std::int64_t>(std::llround(1e9 / opt.tracker_rate_hz));
  const auto latency_ns = static_cast<std::int64_t>(std::llround(opt.latency_s * 1e9));
  struct PendingGoal {
    std::int64_t due;
    protocol::Goal g;
  };
  std::vector<PendingGoal> pending;
  std::uint32_t goal_id = 0;
  Eigen::Vector3d last_sent = Eigen::Vector3d::Zero();  // the last valid goal
  bool have_sent = false;
  const std::int64_t t0 = now;
  std::int64_t next_frame = now;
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
    const double tau = scan_clock(t);
    const Iso R_des = scene.desired(tau);
    const Eigen::Vector3d actual = kin->forward(true_q()).position_mm;
    // The energy sensor streams at 100 Hz, with the tip where the encoders put it.
    if (opt.ept && k % 10 == 0) {
      const bool was_scanning = scanning();
      ept.on_energy(t, received_energy(R_des * scene.T_F_R.inverse(), actual, opt.beam, beam_rng),
                    kin->forward(ctl.q_measured()).position_mm);
      if (was_scanning && !scanning()) scan_end_s = t;
    }
    if (bmode_on && now >= next_image) {
      next_image += image_ns;
      // While following a seen marker, and not during the EPT hold (the robot scans on purpose).
      if (t >= opt.bmode_align.start_s && ref.valid && !scanning()) {
        ++res.bmode_images;
        const std::vector<BmodeDot> robot_dots =
            simulate_bmode_dots(wires, pose(kin->forward(true_q())), opt.bmode_align, image_rng);
        const std::vector<BmodeDot> freehand_dots =
            simulate_bmode_dots(wires, R_des * scene.T_F_R.inverse(), opt.bmode_align, image_rng);
        // The servo error from the encoders, in the robot probe's frame.
        const fw::ToolPose meas = kin->forward(ctl.q_measured());
        const Eigen::Matrix3d R_B_P = meas.orientation.toRotationMatrix();
        const BmodeAligner::Update u = aligner.update(
            robot_dots, predict_robot_dots(freehand_dots, cal.T_F_R),
            ref.servo_error(meas.position_mm, R_B_P, t), image_dt_s, ref.goal_probe(R_B_P));
        if (u.used) dots_sum += static_cast<double>(u.pairs);
      }
    }
    if (now >= next_frame) {
      next_frame += frame_ns;
      ++res.frames;
      const Iso T_T_M = scene.marker_in_tracker(pose(kin->forward(true_q())), tau);
      const bool occluded = t >= opt.occlude_from_s && t < opt.occlude_to_s;
      const bool visible = FollowingScene::in_view(T_T_M) && !occluded;
      res.visible_frames += visible ? 1U : 0U;
      protocol::Goal g;
      g.goal_id = ++goal_id;
      g.sample_time_ns = now;
      g.target_valid = visible;
      Eigen::Vector3d goal = actual;
      Iso measured;
      if (visible && measure_marker(scene, T_T_M, opt.tracker_point_rms_mm, rng, measured)) {
        // T_BE from the controller's measured joints (what the encoders say).
        const Iso T_GOAL = goal_pose(pose(kin->forward(ctl.q_measured())), chain, measured);
        goal = filter.update(T_GOAL.translation(), 1.0 / opt.tracker_rate_hz);
        // Before the EPT scan's offsets: EPT then measures what B-mode left.
        if (opt.bmode) goal += T_GOAL.linear() * aligner.correction();
        if (opt.ept) {
          // Sees the hold, scans across the beam (the goal frame's x and y: the robot probe's
          // lateral axes), then corrects every goal.
          const bool was_scanning = scanning();
          goal = ept.on_goal(t, T_GOAL, goal);
          if (was_scanning && !scanning()) scan_end_s = t;
        }
        ref.set(goal, filter.velocity(), lead_total_s, t, T_GOAL.linear());
        ref.valid = !scanning();  // not with the scan's offsets
        // Within the controller's goal-step limit of the last goal it accepted.
        if (have_sent) goal = limit_step(last_sent, goal, 0.8 * board.safety.goal_step_max_mm);
        last_sent = goal;
        have_sent = true;
      } else {
        g.target_valid = false;
        filter.reset();
        ref.valid = false;
        if (opt.ept) {  // as track follow: the still window starts over too
          if (scanning()) scan_end_s = t;
          ept.on_lost(t);
        }
      }
      for (int i = 0; i < 3; ++i)
        g.position_mm[static_cast<std::size_t>(i)] = static_cast<float>(goal[i]);
      pending.push_back({now + latency_ns, g});
    }
    if (ept.scans_abandoned() > res.ept_failures.size())
      res.ept_failures.push_back(ept.last_failure());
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
    // Not during the EPT hold or a scan either (the robot steps across the beam on purpose),
    // nor 1 s after.
    const bool counted =
        t >= opt.settle_s &&
        !(opt.occlude_from_s >= 0.0 && t >= opt.occlude_from_s && t < opt.occlude_to_s + 1.0) &&
        !(opt.ept && t >= opt.ept_at_s && t < opt.ept_at_s + ept_hold_s + 1.0) && !scanning() &&
        t >= scan_end_s + 1.0;
    if (counted) {
      sq += e * e;
      sum += e;
      bias_sum += R_des.linear().transpose() * (actual - R_des.translation());
      ++n_err;
      res.max_mm = std::max(res.max_mm, e);
    }
    if (k % 10 == 0) res.log.push_back({t, R_des.translation(), actual, !occluded_now});
  }
  if (opt.ept) {
    res.ept_scans = ept.scans_started();
    switch (ept.phase()) {
      case EptFollower::Phase::kDone:
        res.ept_ok = true;
        res.ept_correction_mm = ept.result().correction_mm;
        break;
      case EptFollower::Phase::kScanning:
        res.ept_error = "the run ended during the EPT scan";
        break;
      case EptFollower::Phase::kGaveUp:
        res.ept_error = "gave up after " + std::to_string(ept.scans_abandoned()) +
                        " abandoned scans; the last: " + ept.last_failure();
        break;
      case EptFollower::Phase::kWaiting:
        res.ept_error = ept.scans_abandoned() > 0 ? "the scan was abandoned: " + ept.last_failure()
                                                  : "the follower saw no still second to scan in";
        break;
    }
  }
  if (n_err > 0) {
    res.rms_mm = std::sqrt(sq / static_cast<double>(n_err));
    res.mean_mm = sum / static_cast<double>(n_err);
    res.bias_mm = bias_sum / static_cast<double>(n_err);
  }
  res.bmode_used = aligner.used();
  res.bmode_correction_mm = aligner.correction();
  if (res.bmode_used > 0) res.bmode_dots_per_pair = dots_sum / static_cast<double>(res.bmode_used);
  return res;
}

}  // namespace sonoservo::world
