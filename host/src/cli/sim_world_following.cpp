// `sonoservo sim world --scene following`: the probe-following set-up of the following report in
// real time. The real controller runs the simulated 5-DOF arm (its tool point is the robot
// probe's tip); a technician's freehand probe scans a cylindrical phantom (a figure of eight);
// an optical tracker riding on the robot's end effector measures the freehand probe's marker
// (four points at 0.23 mm RMS, fitted to a pose) and publishes it as OpenIGTLink TRANSFORM
// "ProbeToTracker" (T_Tracker_FreehandMarker), stamped with the frame's time, only while
// the marker is in view and not occluded (a tracker reports nothing for a marker it cannot
// see). The robot probe's received ultrasound energy (world/ept_scan.hpp's simulated beam, the
// report's Table 2) goes out as SENSOR "EptEnergy" [mV] every 10 ms, for `track follow --ept`;
// `--hold at,for` has the technician hold the probe still meanwhile (the figure of eight
// pauses). With `--bmode` it publishes, at 25 Hz, where the phantom's wires cross each probe's
// image plane (world/bmode_align.hpp's simulated phantom and noise) as POINT "RobotBmode" and
// "FreehandBmode" (x lateral, z axial in each image, y 0; both with the images' common stamp):
// the dots an image-processing front end would extract; with `--bmode-images` it sends the
// images themselves instead (2-D IMAGE, world/bmode_image.hpp: speckle and the wires'
// point-spread), from which the follower extracts the dots.
// The scene is world/probe_follow.hpp's, the same one the lock-step experiment uses.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <random>
#include <thread>

#include "board/board_loader.hpp"
#include "calib/frame_graph.hpp"
#include "calib/frame_yaml.hpp"
#include "cli/session_client.hpp"
#include "cli/sim_controller.hpp"
#include "cli/sim_world.hpp"
#include "igtl/codec.hpp"
#include "igtl/server.hpp"
#include "kinematics/factory.hpp"
#include "world/bmode_align.hpp"
#include "world/bmode_image.hpp"
#include "world/probe_follow.hpp"

#ifndef SONOSERVO_ARM_BOARD
#define SONOSERVO_ARM_BOARD "boards/arm5.yaml"
#endif

namespace sonoservo::host {

namespace {

using world::Iso;

std::atomic<bool> g_stop{false};
void on_signal(int /*sig*/) {
  g_stop.store(true);
}

int fail(const std::string& msg) {
  std::fprintf(stderr, "sonoservo sim world --scene following: %s\n", msg.c_str());
  return 1;
}

// The bench calibrations of the scene, as the frame graph `track follow` reads.
std::string calibration_yaml(const world::FollowingCalibration& c, const world::FollowingOptions& o,
                             std::string& error) {
  calib::FrameGraph g;
  const auto add = [&](const char* from, const char* to, const Iso& T, double err) {
    calib::Transform t;
    t.from = from;
    t.to = to;
    t.to_from = T;
    t.error_mm = err;
    t.date = "sonoservo sim world --scene following";
    return g.set(t, error);
  };
  const bool ok = add("Tracker", "EndEffector", c.T_E_T, o.hand_eye_mm) &&
                  add("FreehandProbe", "FreehandMarker", c.T_M_F, o.us_calibration_mm) &&
                  add("RobotProbeGoal", "FreehandProbe", c.T_F_R, 0.0) &&
                  add("RobotProbe", "Tracker", c.T_T_R, o.mock_probe_mm);
  return ok ? calib::to_yaml(g) : std::string();
}

struct Stats {
  double sq = 0.0;
  double sum = 0.0;
  double max = 0.0;
  std::size_t n = 0;
  void add(double e) {
    sq += e * e;
    sum += e;
    max = std::max(max, e);
    ++n;
  }
};

}  // namespace

int run_sim_world_following(const SimWorldOptions& opt) {
  const std::string board_path = opt.board.empty() ? SONOSERVO_ARM_BOARD : opt.board;
  fw::Board board;
  std::string error;
  if (!fw::load_board(board_path, board, error)) return fail(error);
  if (!board.has_sim || board.port.enabled) {
    return fail(board_path + ": the following scene needs a simulated robot without a port");
  }
  fw::KinematicsStorage storage;
  const fw::Kinematics* kin = fw::make_kinematics(board.kinematics, storage);
  if (kin == nullptr) return fail(board_path + ": kinematics could not be built");
  world::FollowingOptions fo;
  fo.tracker_rate_hz = opt.tracker_rate_hz;
  fo.tracker_point_rms_mm = opt.tracker_rms_mm;
  fo.speed_mm_s = opt.probe_speed_mm_s;
  fo.seed = opt.seed;
  fo.us_calibration_mm = opt.us_cal_error_mm;
  // The technician holds the probe still in [hold_at, hold_at + hold_for): the pattern pauses.
  const double hold_at = opt.hold_s.size() == 2 ? opt.hold_s[0] : -1.0;
  const double hold_for = opt.hold_s.size() == 2 ? opt.hold_s[1] : 0.0;
  if (hold_for < 0.0) return fail("--hold: the duration must not be negative");
  const auto pattern_clock = [&](double t) {
    if (hold_at < 0.0 || t < hold_at) return t;
    return t < hold_at + hold_for ? hold_at : t - hold_for;
  };
  if (opt.occlude_s.size() == 2) {
    fo.occlude_from_s = opt.occlude_s[0];
    fo.occlude_to_s = opt.occlude_s[1];
  }
  const auto tip = [&](const fw::JointVector& q) {
    const fw::ToolPose p = kin->forward(q);
    return world::iso_of(p.position_mm, p.orientation);
  };
  // The scene around the workspace view pose (the robot probe over the phantom).
  const world::FollowingScene scene = world::make_following_scene(tip(board.view), fo);
  const world::FollowingCalibration cal = world::estimated_calibration(scene, fo);
  if (!opt.calibration_out.empty()) {
    const std::string yaml = calibration_yaml(cal, fo, error);
    std::ofstream f(opt.calibration_out, std::ios::binary);
    f << yaml;
    if (yaml.empty() || !f) return fail("cannot write " + opt.calibration_out + " " + error);
  }
  std::FILE* truth_log = nullptr;
  if (!opt.truth_log.empty()) {
    truth_log = std::fopen(opt.truth_log.c_str(), "w");
    if (truth_log == nullptr) return fail("cannot write " + opt.truth_log);
    std::fprintf(truth_log,
                 "wall_ns,t_s,visible,desired_x,desired_y,desired_z,actual_x,actual_y,actual_z,"
                 "error_mm\n");
  }
  struct CloseLog {
    std::FILE* f;
    ~CloseLog() {
      if (f != nullptr) std::fclose(f);
    }
  } close_log{truth_log};

  igtl::Server server;
  if (!server.open("127.0.0.1", opt.igtl_port, error)) return fail(error);
  if (!opt.igtl_port_file.empty()) {
    std::ofstream f(opt.igtl_port_file);
    f << server.port() << "\n";
    if (!f) return fail("cannot write " + opt.igtl_port_file);
  }
  SimController ctl;
  if (!ctl.start({opt.ctl_path, board_path, opt.key, opt.listen, opt.ctl_port_file, opt.ctl_log},
                 error)) {
    return fail(error);
  }
  if (!opt.quiet) {
    std::printf(
        "sim world (following): controller pid %d on UDP port %d, OpenIGTLink TRANSFORM "
        "ProbeToTracker on 127.0.0.1:%d at %.0f Hz, tracker noise %.2f mm RMS\n",
        ctl.pid(), ctl.udp_port(), server.port(), fo.tracker_rate_hz, fo.tracker_point_rms_mm);
    std::fflush(stdout);
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  using Clock = std::chrono::steady_clock;
  const auto tick = std::chrono::milliseconds(10);
  const auto frame_period =
      std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / fo.tracker_rate_hz));
  const auto t_start = Clock::now();
  auto next = t_start;
  auto next_frame = t_start;
  std::optional<Clock::time_point> scan_t0;  // the scan starts when the robot reaches the view
  std::mt19937_64 rng(opt.seed);
  std::mt19937_64 beam_rng(opt.seed ^ 0xE97ULL);
  const world::BeamOptions beam;
  igtl::SensorMsg energy_msg{"EptEnergy", 0, igtl::unit_millivolt(), 0, {0.0}};
  std::uint64_t energies = 0;
  const world::BmodeOptions bmode_opt;
  const bool bmode = opt.bmode || opt.bmode_images;
  const std::vector<world::BmodeWire> wires =
      bmode ? world::bmode_phantom_wires(scene.desired(0.0) * scene.T_F_R.inverse(), bmode_opt)
            : std::vector<world::BmodeWire>{};
  std::mt19937_64 image_rng(opt.seed ^ 0xB30DEULL);
  const auto image_period = std::chrono::milliseconds(40);
  auto next_image = t_start;
  std::uint64_t image_pairs = 0;
  const auto dots_msg = [](const char* device, const std::vector<world::BmodeDot>& dots,
                           std::int64_t stamp) {
    igtl::PointMsg m{device, stamp, {}};
    for (std::size_t i = 0; i < dots.size(); ++i) {
      m.points.push_back({"dot" + std::to_string(i), "Bmode",
                          Eigen::Vector3d(dots[i].x(), 0.0, dots[i].y()), 0.5});
    }
    return m;
  };
  std::vector<igtl::Message> inbox;
  Stats stats;
  Stats before_hold;  // the same, split around the hold
  Stats after_hold;
  std::uint64_t frames = 0;
  std::uint64_t sent = 0;
  Eigen::Vector3d occl_start = Eigen::Vector3d::Zero();
  bool occl_marked = false;
  double moved_occluded = 0.0;
  double last_unseen_t = -1e9;
  fw::JointVector q = fw::JointVector::Zero();
  while (!g_stop.load()) {
    const auto now = Clock::now();
    if (opt.duration_s > 0.0 && now - t_start > std::chrono::duration<double>(opt.duration_s)) {
      break;
    }
    if (!ctl.running()) return fail("the controller exited");
    if (ctl.read_truth(board, q)) {
      const Iso T_B_E = tip(q);
      const Eigen::Vector3d actual = T_B_E.translation();
      if (!scan_t0 && (actual - scene.T_B_E0.translation()).norm() < 2.0) scan_t0 = now;
      const double t = scan_t0 ? std::chrono::duration<double>(now - *scan_t0).count() : 0.0;
      const bool occluded = scan_t0 && t >= fo.occlude_from_s && t < fo.occlude_to_s;
      const double tau = pattern_clock(t);
      const Iso T_T_M = scene.marker_in_tracker(T_B_E, tau);
      // Seen: in the tracker's field of measurement (it rides on the robot, so a robot that
      // holds while the freehand probe moves on can lose it) and not occluded.
      const bool seen = world::FollowingScene::in_view(T_T_M) && !occluded;
      if (!seen) last_unseen_t = t;
      if (now >= next_frame) {
        // A tracker acquires on its own grid, however late this loop runs: the frame is posed
        // and stamped at its acquisition time, and the frames this loop missed are skipped.
        // (Stamping at the send time instead gave frames a millisecond apart after a stall.)
        const auto late = now - next_frame;
        while (next_frame <= now) next_frame += frame_period;
        ++frames;
        const double t_acq =
            scan_t0 ? std::max(0.0, t - std::chrono::duration<double>(late).count()) : 0.0;
        const Iso T_T_M_acq = scene.marker_in_tracker(T_B_E, pattern_clock(t_acq));
        const bool seen_acq = world::FollowingScene::in_view(T_T_M_acq) &&
                              !(scan_t0 && t_acq >= fo.occlude_from_s && t_acq < fo.occlude_to_s);
        Iso measured;
        if (seen_acq &&
            world::measure_marker(scene, T_T_M_acq, fo.tracker_point_rms_mm, rng, measured) &&
            server.clients() > 0) {
          const std::int64_t stamp =
              wall_clock_ns() - std::chrono::duration_cast<std::chrono::nanoseconds>(late).count();
          if (server.send_transform("ProbeToTracker", measured, stamp) > 0) ++sent;
        }
      }
      if (scan_t0) {
        const Iso R_des = scene.desired(tau);
        const Eigen::Vector3d desired = R_des.translation();
        const double e = (actual - desired).norm();
        if (bmode && now >= next_image && server.clients() > 0) {
          next_image += image_period;
          if (next_image < now) next_image = now + image_period;
          // Both images at this instant, from the true poses.
          const std::int64_t stamp = wall_clock_ns();
          const std::vector<world::BmodeDot> robot_dots =
              world::simulate_bmode_dots(wires, T_B_E, bmode_opt, image_rng);
          const std::vector<world::BmodeDot> freehand_dots = world::simulate_bmode_dots(
              wires, R_des * scene.T_F_R.inverse(), bmode_opt, image_rng);
          if (opt.bmode_images) {
            // Each image in its probe's frame (the image's geometry places it there).
            server.send_image("RobotBmode",
                              world::render_bmode_image(robot_dots, bmode_opt, {}, image_rng),
                              Iso::Identity(), stamp);
            server.send_image("FreehandBmode",
                              world::render_bmode_image(freehand_dots, bmode_opt, {}, image_rng),
                              Iso::Identity(), stamp);
          } else {
            server.send(dots_msg("RobotBmode", robot_dots, stamp));
            server.send(dots_msg("FreehandBmode", freehand_dots, stamp));
          }
          ++image_pairs;
        }
        if (server.clients() > 0) {
          energy_msg.timestamp_ns = wall_clock_ns();
          energy_msg.values[0] =
              world::received_energy(R_des * scene.T_F_R.inverse(), actual, beam, beam_rng);
          if (server.send(energy_msg) > 0) ++energies;
        }
        // Statistics while the marker is seen, from 1 s after it was last lost; not during the
        // hold (an EPT scan moves the robot across the beam on purpose) nor 1 s after.
        const bool in_hold = hold_at >= 0.0 && t >= hold_at && t < hold_at + hold_for + 1.0;
        if (t >= fo.settle_s && seen && t - last_unseen_t >= 1.0 && !in_hold) {
          stats.add(e);
          if (hold_at >= 0.0) (t < hold_at ? before_hold : after_hold).add(e);
        }
        if (occluded && t >= fo.occlude_from_s + 0.5) {
          if (!occl_marked) occl_start = actual;
          occl_marked = true;
          moved_occluded = std::max(moved_occluded, (actual - occl_start).norm());
        }
        if (truth_log != nullptr) {
          std::fprintf(truth_log, "%lld,%.3f,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n",
                       static_cast<long long>(wall_clock_ns()), t, seen ? 1 : 0, desired.x(),
                       desired.y(), desired.z(), actual.x(), actual.y(), actual.z(), e);
          if (stats.n % 50 == 0) std::fflush(truth_log);
        }
      }
    }
    next += tick;
    const auto after = Clock::now();
    if (next < after) next = after;
    inbox.clear();
    server.poll(inbox,
                static_cast<int>(
                    std::chrono::duration_cast<std::chrono::milliseconds>(next - after).count()));
    std::this_thread::sleep_until(next);
  }
  const int status = ctl.stop(2000);
  if (!opt.quiet) {
    const double n = stats.n > 0 ? static_cast<double>(stats.n) : 1.0;
    std::printf(
        "sim world (following): %llu tracker frames, %llu TRANSFORMs, %llu SENSORs and %llu "
        "B-mode image pairs sent, %zu client(s), controller exit %d\n",
        static_cast<unsigned long long>(frames), static_cast<unsigned long long>(sent),
        static_cast<unsigned long long>(energies), static_cast<unsigned long long>(image_pairs),
        server.clients(), status);
    if (stats.n > 0) {
      std::printf(
          "following error (true probe tip vs where it should be, after %.0f s, marker seen "
          "for 1 s): "
          "RMS %.2f mm, mean %.2f mm, max %.2f mm over %zu samples\n",
          fo.settle_s, std::sqrt(stats.sq / n), stats.sum / n, stats.max, stats.n);
    } else {
      std::printf("following error: no samples (the robot never reached the view pose)\n");
    }
    if (occl_marked) std::printf("moved while occluded: %.2f mm\n", moved_occluded);
    const auto rms = [](const Stats& st) {
      return st.n > 0 ? std::sqrt(st.sq / static_cast<double>(st.n)) : 0.0;
    };
    if (before_hold.n > 0 && after_hold.n > 0) {
      std::printf(
          "following error before the hold: RMS %.2f mm over %zu samples; after it: RMS %.2f "
          "mm over %zu samples\n",
          rms(before_hold), before_hold.n, rms(after_hold), after_hold.n);
    }
  }
  return 0;
}

}  // namespace sonoservo::host
