#include "cli/sim_world.hpp"

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>
#include <thread>

#include "board/board_loader.hpp"
#include "calib/frame_graph.hpp"
#include "calib/frame_yaml.hpp"
#include "cli/session_client.hpp"
#include "cli/sim_controller.hpp"
#include "igtl/server.hpp"
#include "world/sim_scanner.hpp"
#include "world/world_geometry.hpp"

#ifndef SONOSERVO_PORT_BOARD
#define SONOSERVO_PORT_BOARD "boards/phantom_premium_1_5.yaml"
#endif

namespace sonoservo::host {

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int /*sig*/) {
  g_stop.store(true);
}

bool write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  return static_cast<bool>(f);
}

int fail(const std::string& msg) {
  std::fprintf(stderr, "sonoservo sim world: %s\n", msg.c_str());
  return 1;
}

}  // namespace

CLI::App* add_sim_world_command(CLI::App& sim, SimWorldOptions& opt) {
  auto* c = sim.add_subcommand(
      "world",
      "the servoing set-up in real time: controller on the simulated robot, simulated "
      "3D ultrasound served over OpenIGTLink (docs/experiments.md)");
  c->add_option("--ctl", opt.ctl_path, "sonoservo-ctl to start (default: beside this program)");
  c->add_option("--board", opt.board, "board file (a port robot with simulation)");
  c->add_option("--key", opt.key, "pre-shared key file (created with a fresh key when absent)")
      ->required();
  c->add_option("--listen", opt.listen, "the controller's UDP address HOST:PORT");
  c->add_option("--ctl-port-file", opt.ctl_port_file, "write the controller's UDP port here");
  c->add_option("--igtl-port", opt.igtl_port, "OpenIGTLink server port (0: any free one)")
      ->check(CLI::Range(0, 65535));
  c->add_option("--igtl-port-file", opt.igtl_port_file, "write the OpenIGTLink port here");
  c->add_option("--calibration-out", opt.calibration_out,
                "write the registration (Image → Robot, with its error) for the tracker");
  c->add_option("--ctl-log", opt.ctl_log, "the controller's event log (its --log FILE)");
  c->add_option("--rate", opt.rate_hz, "volumes per second")->check(CLI::Range(0.1, 100.0));
  c->add_option("--duration", opt.duration_s, "seconds to run (0: until interrupted)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--port-error", opt.port_error_mm,
                "x,y,z [mm]: the controller's port is off from the true one by this")
      ->delimiter(',')
      ->expected(3);
  c->add_option("--registration-error-deg", opt.registration_error_deg,
                "rotation error of the written registration [deg]");
  c->add_option("--registration-error-mm", opt.registration_error_mm,
                "translation error of the written registration [mm]");
  c->add_option("--noise", opt.noise, "speckle and noise level (1: the simulator's default)")
      ->check(CLI::Range(0.0, 2.0));
  c->add_option("--seed", opt.seed, "random seed of the volumes");
  c->add_option("--subrays", opt.subrays,
                "simulator sub-rays per voxel column (1: fastest; 3: its own quality)")
      ->check(CLI::Range(1, 8));
  c->add_flag("--quiet", opt.quiet, "print only errors");
  c->add_option("--truth-log", opt.truth_log,
                "CSV of the truth: per volume (servo scene) or per tracker frame (following)");
  c->add_option("--theta-deg", opt.theta_deg, "the instrument's roll about its shaft [deg]")
      ->check(CLI::Range(-1.0, 360.0));
  c->add_option("--scene", opt.scene,
                "servo: the instrument on the PHANToM, imaged by 3D ultrasound; following: the "
                "5-DOF arm's probe following a freehand probe seen by an optical tracker")
      ->check(CLI::IsMember({"servo", "following"}));
  c->add_option("--tracker-rate", opt.tracker_rate_hz, "following: tracker frames per second")
      ->check(CLI::Range(1.0, 200.0));
  c->add_option("--tracker-rms", opt.tracker_rms_mm, "following: tracker point noise [mm RMS]")
      ->check(CLI::Range(0.0, 5.0));
  c->add_option("--probe-speed", opt.probe_speed_mm_s,
                "following: the freehand probe's peak speed [mm/s]")
      ->check(CLI::Range(0.0, 50.0));
  c->add_option("--occlude", opt.occlude_s, "following: from,to [s]: the marker is hidden")
      ->delimiter(',')
      ->expected(2);
  c->add_option("--hold", opt.hold_s,
                "following: at,for [s]: the technician holds the probe still (for EPT)")
      ->delimiter(',')
      ->expected(2);
  c->add_flag("--bmode", opt.bmode,
              "following: publish the dots of the phantom's wires in both probes' B-mode images "
              "(POINT RobotBmode, FreehandBmode; 25 Hz)");
  c->add_flag("--bmode-images", opt.bmode_images,
              "following: publish both probes' B-mode images instead (2-D IMAGE RobotBmode, "
              "FreehandBmode, 0.2 mm pixels; the follower extracts the dots)");
  c->add_option("--us-cal-error", opt.us_cal_error_mm,
                "following: error of the freehand probe's ultrasound calibration [mm]")
      ->check(CLI::Range(0.0, 10.0));
  return c;
}

int run_sim_world(const SimWorldOptions& opt) {
  if (opt.scene == "following") return run_sim_world_following(opt);
  const std::string board_path = opt.board.empty() ? SONOSERVO_PORT_BOARD : opt.board;
  fw::Board board;
  std::string error;
  if (!fw::load_board(board_path, board, error)) return fail(error);
  world::ScannerOptions so;
  so.noise = opt.noise;
  so.subrays = opt.subrays;
  so.port_error_mm = {opt.port_error_mm[0], opt.port_error_mm[1], opt.port_error_mm[2]};
  world::SimScanner scanner;
  if (!scanner.init(board, so, error)) return fail(error);
  if (opt.theta_deg >= 0.0) scanner.set_theta(opt.theta_deg * std::numbers::pi / 180.0);
  // The truth per volume (the true tip in the image and robot frames, the true port), flushed
  // per row so a reader has every volume rendered before SIGTERM.
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> truth_log(nullptr, &std::fclose);
  if (!opt.truth_log.empty()) {
    truth_log.reset(std::fopen(opt.truth_log.c_str(), "w"));
    if (!truth_log) return fail("cannot write " + opt.truth_log);
    std::fprintf(truth_log.get(),
                 "wall_ns,t_s,ok,marker_in_image,tip_x,tip_y,tip_z,tip_robot_x,tip_robot_y,"
                 "tip_robot_z,port_x,port_y,port_z\n");
    std::fflush(truth_log.get());
  }

  // The registration a bench calibration would give.
  if (!opt.calibration_out.empty()) {
    calib::FrameGraph g;
    calib::Transform t;
    t.from = "Image";
    t.to = "Robot";
    t.to_from =
        world::perturb(scanner.T_r_i(), opt.registration_error_deg,
                       Eigen::Vector3d(1.0, -1.0, 1.0).normalized() * opt.registration_error_mm);
    t.error_mm = opt.registration_error_mm;
    t.date = "sonoservo sim world";
    if (!g.set(t, error)) return fail(error);
    if (!write_text(opt.calibration_out, calib::to_yaml(g))) {
      return fail("cannot write " + opt.calibration_out);
    }
  }

  igtl::Server server;
  if (!server.open("127.0.0.1", opt.igtl_port, error)) return fail(error);
  if (!opt.igtl_port_file.empty() &&
      !write_text(opt.igtl_port_file, std::to_string(server.port()) + "\n")) {
    return fail("cannot write " + opt.igtl_port_file);
  }

  SimController ctl;
  if (!ctl.start({opt.ctl_path, board_path, opt.key, opt.listen, opt.ctl_port_file, opt.ctl_log},
                 error)) {
    return fail(error);
  }
  if (!opt.quiet) {
    std::printf(
        "sim world: controller pid %d on UDP port %d, OpenIGTLink IMAGE on 127.0.0.1:%d, "
        "%.0f volumes/s, true port off by (%.1f, %.1f, %.1f) mm\n",
        ctl.pid(), ctl.udp_port(), server.port(), opt.rate_hz, so.port_error_mm.x(),
        so.port_error_mm.y(), so.port_error_mm.z());
    std::fflush(stdout);
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / opt.rate_hz));
  const auto t0 = std::chrono::steady_clock::now();
  auto next = t0;
  volume::Volume vol;
  std::vector<igtl::Message> inbox;
  std::uint64_t frame = 0;
  std::uint64_t late = 0;
  double render_s = 0.0;
  double send_s = 0.0;
  while (!g_stop.load()) {
    if (opt.duration_s > 0.0 &&
        std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(opt.duration_s)) {
      break;
    }
    if (!ctl.running()) return fail("the controller exited");
    fw::JointVector q;
    if (ctl.read_truth(board, q)) {
      // Stamped with the instant it shows (the joints just read), as a scanner stamps its
      // acquisition: the ~30 ms the simulator then spends rendering is not the image's age.
      // (Stamping after the render made the servo overshoot by 30 ms × the speed.)
      const std::int64_t stamp = wall_clock_ns();
      const auto a = std::chrono::steady_clock::now();
      const world::ScanTruth st = scanner.scan(q, opt.seed * 1'000'003ULL + frame, vol);
      const auto b = std::chrono::steady_clock::now();
      // Packing a 4.5 MB IMAGE costs ~18 ms: only when someone listens.
      if (server.clients() > 0)
        server.send_image("Image", vol, Eigen::Isometry3d::Identity(), stamp);
      const auto c = std::chrono::steady_clock::now();
      if (truth_log) {
        const Eigen::Vector3d tr = scanner.T_r_i() * st.tip_image_mm;
        const Eigen::Vector3d port = scanner.true_port();
        std::fprintf(
            truth_log.get(), "%lld,%.4f,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n",
            static_cast<long long>(stamp), std::chrono::duration<double>(a - t0).count(),
            st.ok ? 1 : 0, st.marker_in_image ? 1 : 0, st.tip_image_mm.x(), st.tip_image_mm.y(),
            st.tip_image_mm.z(), tr.x(), tr.y(), tr.z(), port.x(), port.y(), port.z());
        std::fflush(truth_log.get());
      }
      render_s += std::chrono::duration<double>(b - a).count();
      send_s += std::chrono::duration<double>(c - b).count();
      ++frame;
    }
    inbox.clear();
    next += period;
    const auto now = std::chrono::steady_clock::now();
    if (next < now) {
      ++late;
      next = now;
    }
    const auto wait_ms = std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count();
    server.poll(inbox, static_cast<int>(std::max<std::int64_t>(0, wait_ms)));
    std::this_thread::sleep_until(next);
  }
  const int status = ctl.stop(2000);
  if (!opt.quiet) {
    const double n = frame > 0 ? static_cast<double>(frame) : 1.0;
    std::printf(
        "sim world: %llu volumes sent (%llu periods late), mean render %.1f ms, mean "
        "send %.1f ms, %zu client(s), controller exit %d\n",
        static_cast<unsigned long long>(frame), static_cast<unsigned long long>(late),
        1e3 * render_s / n, 1e3 * send_s / n, server.clients(), status);
  }
  return 0;
}

}  // namespace sonoservo::host
