#include "cli/sim_world.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "board/board_loader.hpp"
#include "calib/frame_graph.hpp"
#include "calib/frame_yaml.hpp"
#include "cli/session_client.hpp"
#include "cli/spawn.hpp"
#include "igtl/server.hpp"
#include "sonoservo/protocol/mac.hpp"
#include "sonoservo/protocol_io/keyfile.hpp"
#include "sonoservo/protocol_io/sim_truth.hpp"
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
  c->add_flag("--quiet", opt.quiet, "print only errors");
  return c;
}

int run_sim_world(const SimWorldOptions& opt) {
  if (!protocol::crypto_init()) return fail("libsodium failed to initialise");
  const std::string board_path = opt.board.empty() ? SONOSERVO_PORT_BOARD : opt.board;
  fw::Board board;
  std::string error;
  if (!fw::load_board(board_path, board, error)) return fail(error);
  world::ScannerOptions so;
  so.noise = opt.noise;
  so.port_error_mm = {opt.port_error_mm[0], opt.port_error_mm[1], opt.port_error_mm[2]};
  world::SimScanner scanner;
  if (!scanner.init(board, so, error)) return fail(error);

  // Key: use the given file, or create it.
  if (!std::filesystem::exists(opt.key)) {
    protocol::Key key{};
    protocol::random_bytes(key);
    if (!protocol_io::write_key_file(opt.key, key, false, error)) return fail(error);
  }
  char tmpl[] = "/tmp/sonoservo-world-XXXXXX";
  if (::mkdtemp(tmpl) == nullptr) return fail("cannot create a temporary directory");
  const std::filesystem::path dir(tmpl);
  struct Cleanup {
    std::filesystem::path d;
    std::string truth;  // set below; removed too if the controller could not remove it
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
      if (!truth.empty()) std::filesystem::remove(truth, ec);
    }
  } cleanup{dir, {}};
  std::error_code ec;
  // The truth file on a tmpfs where there is one, so the controller's writes never cause page
  // faults from writeback (the controller warns otherwise).
  std::string truth_path = (dir / "truth").string();
  if (std::filesystem::is_directory("/dev/shm", ec)) {
    truth_path = "/dev/shm/";
    truth_path.append(dir.filename().string()).append("-truth");
  }
  cleanup.truth = truth_path;
  const std::string port_path =
      opt.ctl_port_file.empty() ? (dir / "port").string() : opt.ctl_port_file;
  std::filesystem::remove(port_path, ec);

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

  const std::string ctl = opt.ctl_path.empty() ? executable_dir() + "/sonoservo-ctl" : opt.ctl_path;
  ChildProcess child;
  std::vector<std::string> argv = {
      ctl,        "--board",  board_path,      "--key",   opt.key,
      "--listen", opt.listen, "--port-file",   port_path, "--sim-truth",
      truth_path, "--quiet",  "--rt-priority", "10",      "--overrun-limit",
      "50"};
  if (!opt.ctl_log.empty()) {
    argv.emplace_back("--log");
    argv.push_back(opt.ctl_log);
  }
  if (!child.start(argv, error)) return fail(error);
  protocol_io::SimTruthReader truth;
  bool opened = false;
  int ctl_port = 0;
  for (int i = 0; i < 500 && (!opened || ctl_port == 0); ++i) {  // up to 5 s
    if (!opened) opened = truth.open(truth_path, error);
    if (ctl_port == 0) {
      std::ifstream f(port_path);
      if (!(f >> ctl_port)) ctl_port = 0;
    }
    if (!child.running()) break;
    if (!opened || ctl_port == 0) ::usleep(10'000);
  }
  if (!opened || ctl_port == 0) {
    return fail(ctl + " did not start (" + (opened ? "no port file" : error) + ")");
  }
  if (!opt.quiet) {
    std::printf(
        "sim world: controller pid %d on UDP port %d, OpenIGTLink IMAGE on 127.0.0.1:%d, "
        "%.0f volumes/s, true port off by (%.1f, %.1f, %.1f) mm\n",
        child.pid(), ctl_port, server.port(), opt.rate_hz, so.port_error_mm.x(),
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
    if (!child.running()) return fail("the controller exited");
    protocol_io::SimTruthSample s;
    if (truth.read(s)) {
      fw::JointVector q = fw::JointVector::Zero();
      for (std::size_t i = 0; i < s.n_joints && i < board.n_joints; ++i) {
        q[static_cast<Eigen::Index>(i)] = s.position[i];
      }
      const auto a = std::chrono::steady_clock::now();
      scanner.scan(q, opt.seed * 1'000'003ULL + frame, vol);
      // Stamped when the volume exists (a scanner stamps its acquisition, not our render cost).
      const std::int64_t stamp = wall_clock_ns();
      const auto b = std::chrono::steady_clock::now();
      // Packing a 4.5 MB IMAGE costs ~18 ms: only when someone listens.
      if (server.clients() > 0)
        server.send_image("Image", vol, Eigen::Isometry3d::Identity(), stamp);
      const auto c = std::chrono::steady_clock::now();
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
  const int status = child.stop(2000);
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
