#include "cli/track_live.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <deque>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <variant>

#include "board/board_loader.hpp"
#include "calib/frame_yaml.hpp"
#include "calib/port.hpp"
#include "cli/accuracy_stats.hpp"
#include "cli/host_port.hpp"
#include "cli/latest_slot.hpp"
#include "cli/session_client.hpp"
#include "cli/session_startup.hpp"
#include "detect/detector.hpp"
#include "detect/pose_filter.hpp"
#include "igtl/client.hpp"
#include "igtl/server.hpp"
#include "kinematics/factory.hpp"
#include "link/host_link.hpp"
#include "sonoservo/protocol/describe.hpp"
#include "sonoservo/protocol/mac.hpp"
#include "sonoservo/protocol_io/keyfile.hpp"
#include "world/servo_policy.hpp"

namespace sonoservo::host {

namespace {

using Clock = std::chrono::steady_clock;
using protocol::CommandCode;
using protocol::Mode;
using protocol::Reason;

std::atomic<bool> g_stop{false};
void on_signal(int /*sig*/) {
  g_stop.store(true);
}

int fail(const std::string& msg, int code = 1) {
  std::fprintf(stderr, "sonoservo track live: %s\n", msg.c_str());
  return code;
}

struct Target {
  Eigen::Vector3d image_mm = Eigen::Vector3d::Zero();
  double dwell_s = 0.0;
  double speed_mm_s = -1.0;  // GOAL speed limit while at this target (< 0: --speed)
};

bool read_targets(const std::string& path, double dwell, std::vector<Target>& out,
                  std::string& error) {
  std::ifstream f(path);
  if (!f) {
    error = path + ": cannot open";
    return false;
  }
  std::string line;
  for (int n = 1; std::getline(f, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream is(line);
    Target t;
    t.dwell_s = dwell;
    if (!(is >> t.image_mm.x() >> t.image_mm.y() >> t.image_mm.z()) || !t.image_mm.allFinite()) {
      error = path + ":" + std::to_string(n) + ": expected x,y,z[,dwell_s[,speed_mm_s]] in mm";
      return false;
    }
    double d = 0.0;
    if (is >> d) {
      if (!(d > 0.0) || !std::isfinite(d)) {
        error = path + ":" + std::to_string(n) + ": dwell must be a positive number of seconds";
        return false;
      }
      t.dwell_s = d;
      double v = 0.0;
      if (is >> v) {
        if (!(v >= 0.0) || !std::isfinite(v)) {
          error = path + ":" + std::to_string(n) + ": speed must be ≥ 0 mm/s";
          return false;
        }
        t.speed_mm_s = v;
      }
    }
    out.push_back(t);
  }
  return true;
}

// One received volume and when it was taken.
struct VolumeIn {
  volume::Volume vol;
  Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();  // index·spacing → image frame
  std::int64_t taken_mono_ns = 0;
  std::int64_t stamp_rt_ns = 0;
};

// One analysed volume.
struct PoseOut {
  bool valid = false;
  Eigen::Isometry3d T_i_m = Eigen::Isometry3d::Identity();
  Eigen::Vector3d tip_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  std::int64_t taken_mono_ns = 0;
  std::int64_t stamp_rt_ns = 0;
  std::uint64_t seq = 0;
};

}  // namespace

CLI::App* add_track_live_command(CLI::App& track, TrackLiveOptions& opt) {
  auto* c = track.add_subcommand(
      "live", "servo the instrument to image targets: OpenIGTLink volumes in, GOALs out");
  c->add_option("--igtl", opt.igtl,
                "OpenIGTLink server to connect to, HOST:PORT (default 127.0.0.1:18944 unless "
                "--igtl-listen alone)");
  c->add_option("--igtl-listen", opt.igtl_listen,
                "also be an OpenIGTLink server on this port (3D Slicer: POINT/TRANSFORM targets "
                "in, the instrument out; 0: any free port)")
      ->check(CLI::Range(0, 65535));
  c->add_option("--igtl-port-file", opt.igtl_port_file, "write the server's port to this file");
  c->add_option("--controller", opt.controller, "the controller's UDP address HOST:PORT");
  c->add_option("--key", opt.key, "pre-shared key file")->required();
  c->add_option("--calibration", opt.calibration,
                "frame-graph YAML with the registration (Image → Robot)")
      ->required();
  c->add_option("--image-frame", opt.image_frame, "name of the image frame in the calibration");
  c->add_option("--robot-frame", opt.robot_frame, "name of the robot frame in the calibration");
  c->add_option("--target", opt.targets, "x,y,z [mm, image frame]; repeat for a sequence")
      ->delimiter(',');
  c->add_option("--targets-file", opt.targets_file, "CSV of x,y,z[,dwell_s[,speed_mm_s]] per line");
  c->add_option("--dwell", opt.dwell_s, "seconds per target")->check(CLI::PositiveNumber);
  c->add_option("--speed", opt.speed_mm_s, "GOAL speed limit [mm/s] (0: the board's)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--gain", opt.gain, "closed-loop gain k in (0, 1]")->check(CLI::Range(0.001, 1.0));
  c->add_option("--waypoints", opt.waypoints_mm, "carrot spacing on the image path [mm]")
      ->check(CLI::NonNegativeNumber);
  c->add_flag("--absolute", opt.absolute, "the paper's eq. 2 mapping instead of the closed loop");
  c->add_option("--board", opt.board, "the controller's board file (needed by --online-port)");
  c->add_flag("--online-port", opt.online_port, "estimate the port and send SET_PORT");
  c->add_option("--duration", opt.duration_s, "seconds (0: until the targets are done)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--log", opt.log, "CSV of every analysed volume");
  c->add_option("--port-log", opt.port_log, "CSV of every port estimate sent (--online-port)");
  c->add_option("--depth-axis", opt.depth_axis, "image axis pointing away from the probe")
      ->check(CLI::Range(0, 2));
  c->add_flag("--no-start", opt.no_start, "the robot is already enabled and homed");
  c->add_flag("--keep-enabled", opt.keep_enabled, "at the end stop and hold, do not shut down");
  c->add_flag("--quiet", opt.quiet, "print only errors and the summary");
  return c;
}

int run_track_live(const TrackLiveOptions& opt) {
  // Options and files first: nothing starts until they are good.
  std::vector<Target> targets;
  if (opt.targets.size() % 3 != 0) return fail("--target: expected x,y,z triples", 2);
  for (std::size_t i = 0; i + 2 < opt.targets.size(); i += 3) {
    targets.push_back({{opt.targets[i], opt.targets[i + 1], opt.targets[i + 2]}, opt.dwell_s});
  }
  std::string error;
  if (!opt.targets_file.empty() && !read_targets(opt.targets_file, opt.dwell_s, targets, error)) {
    return fail(error);
  }
  if (targets.empty()) return fail("no target: give --target x,y,z or --targets-file", 2);
  protocol_io::Address addr;
  if (!protocol_io::parse_endpoint(opt.controller, protocol::kDefaultPort, addr, error)) {
    return fail("--controller: expected HOST:PORT: " + error, 2);
  }
  std::string igtl_host;
  int igtl_port = 0;
  // A client unless only --igtl-listen was given; both: volumes from PLUS, targets from Slicer.
  const bool want_client = !opt.igtl.empty() || opt.igtl_listen < 0;
  const std::string igtl_to = opt.igtl.empty() ? "127.0.0.1:18944" : opt.igtl;
  if (want_client && !split_host_port(igtl_to, igtl_host, igtl_port)) {
    return fail("--igtl: expected HOST:PORT, got '" + igtl_to + "'", 2);
  }
  if (!opt.igtl_port_file.empty() && opt.igtl_listen < 0) {
    return fail("--igtl-port-file needs --igtl-listen", 2);
  }
  calib::FrameGraph graph;
  {
    std::ifstream f(opt.calibration);
    if (!f) return fail(opt.calibration + ": cannot open");
    std::stringstream ss;
    ss << f.rdbuf();
    if (!calib::from_yaml(ss.str(), opt.calibration, graph, error)) return fail(error);
  }
  const calib::FrameLookup reg = graph.lookup(opt.robot_frame, opt.image_frame);
  if (!reg.ok) return fail(opt.calibration + ": " + reg.error);
  fw::Board board;
  fw::KinematicsStorage kin_storage;
  const fw::Kinematics* kin = nullptr;
  if (opt.online_port) {
    if (opt.board.empty()) return fail("--online-port needs --board (the controller's board)", 2);
    if (!fw::load_board(opt.board, board, error)) return fail(error);
    kin = fw::make_kinematics(board.kinematics, kin_storage);
    if (kin == nullptr) return fail(opt.board + ": kinematics could not be built");
  }
  if (!protocol::crypto_init()) return fail("libsodium failed to initialise");
  protocol::Key key{};
  if (!protocol_io::load_key_file(opt.key, key, error)) return fail(error);

  // The controller session.
  HostLink link(key, protocol::EndpointConfig{});
  if (!link.open(addr, error)) return fail(error);
  SessionClient s(link, opt.quiet);
  if (!s.wait_for([&link] { return link.endpoint().established(); }, 3.0) ||
      !s.wait_for([&s] { return s.states > 0; }, 2.0)) {
    return fail("no session with the controller at " + opt.controller +
                " (not running, or a different key)");
  }
  if (!bring_up(s, {opt.no_start, false, 15.0}, error)) return fail(error);

  // Acquisition thread: OpenIGTLink in and out.
  LatestSlot<VolumeIn> volumes;
  LatestSlot<PoseOut> poses;
  std::mutex targets_m;
  std::optional<Target> igtl_target;  // the newest target from POINT / TRANSFORM
  std::string igtl_target_from;       // its type and device
  std::mutex send_m;
  std::optional<PoseOut> to_send;
  std::atomic<bool> running{true};
  std::atomic<std::uint64_t> igtl_unknown{0};
  std::atomic<std::uint64_t> igtl_malformed{0};
  std::atomic<std::uint64_t> igtl_disconnects{0};
  std::unique_ptr<igtl::Client> client;
  std::unique_ptr<igtl::Server> server;
  if (opt.igtl_listen >= 0) {
    server = std::make_unique<igtl::Server>();
    if (!server->open("0.0.0.0", opt.igtl_listen, error)) return fail(error);
    if (!opt.igtl_port_file.empty()) {
      std::ofstream f(opt.igtl_port_file);
      f << server->port() << "\n";
      if (!f) return fail("cannot write " + opt.igtl_port_file);
    }
  }
  if (want_client) {
    client = std::make_unique<igtl::Client>();
    if (!client->connect(igtl_host, igtl_port, error) && !client->connected()) {
      if (!opt.quiet) std::printf("OpenIGTLink: %s; retrying\n", error.c_str());
    }
  }
  const std::int64_t rt_minus_mono = wall_clock_ns() - session_now_ns();
  std::thread acq([&] {
    std::vector<igtl::Message> inbox;
    VolumeIn v;
    while (running.load()) {
      inbox.clear();
      if (server) server->poll(inbox, client ? 0 : 10);
      if (client) client->poll(inbox, 10);
      for (igtl::Message& m : inbox) {
        if (auto* im = std::get_if<igtl::ImageMsg>(&m)) {
          // Image frame = the IMAGE's reference frame; axis-aligned images only.
          const Eigen::Matrix4d T4 = im->T_ref_image * im->volume.geometry.T_space_index();
          const Eigen::Matrix3d R =
              T4.topLeftCorner<3, 3>() * im->volume.geometry.spacing_mm.cwiseInverse().asDiagonal();
          if (!(R - Eigen::Matrix3d::Identity()).isZero(1e-6)) {
            igtl_malformed.fetch_add(1);
            continue;
          }
          std::swap(v.vol, im->volume);
          v.vol.geometry.origin_mm.setZero();
          v.vol.geometry.direction.setIdentity();
          v.offset_mm = T4.topRightCorner<3, 1>();
          v.stamp_rt_ns = im->timestamp_ns;
          v.taken_mono_ns = stamp_to_session_ns(im->timestamp_ns, rt_minus_mono);
          volumes.put(v);
        } else if (auto* pm = std::get_if<igtl::PointMsg>(&m)) {
          if (!pm->points.empty()) {
            std::lock_guard<std::mutex> lock(targets_m);
            igtl_target = Target{pm->points.front().position_mm, opt.dwell_s};
            igtl_target_from = "POINT " + pm->device;
          }
        } else if (auto* tm = std::get_if<igtl::TransformMsg>(&m)) {
          if (tm->device.rfind("Target", 0) == 0) {
            std::lock_guard<std::mutex> lock(targets_m);
            igtl_target = Target{tm->T.translation(), opt.dwell_s};
            igtl_target_from = "TRANSFORM " + tm->device;
          }
        }
      }
      std::optional<PoseOut> p;
      {
        std::lock_guard<std::mutex> lock(send_m);
        std::swap(p, to_send);
      }
      if (p && p->valid) {
        if (server) server->send_transform("InstrumentToImage", p->T_i_m, wall_clock_ns());
        if (client) client->send_transform("InstrumentToImage", p->T_i_m, wall_clock_ns());
      }
      igtl::Counters c{};
      for (const igtl::Counters* e :
           {server ? &server->counters() : nullptr, client ? &client->counters() : nullptr}) {
        if (e == nullptr) continue;
        c.unknown += e->unknown;
        c.malformed += e->malformed + e->unsupported;
        c.disconnects += e->disconnects;
      }
      igtl_unknown.store(c.unknown);
      igtl_malformed.store(c.malformed);
      igtl_disconnects.store(c.disconnects);
    }
  });

  // Analysis thread: the tracker on the newest volume.
  detect::DetectorOptions dopt;
  dopt.depth_axis = opt.depth_axis;
  std::thread ana([&] {
    detect::Detector det(dopt);
    detect::PoseFilter filter({}, dopt.geometry);
    VolumeIn v;
    PoseOut p;
    std::uint64_t seq = 0;
    while (running.load()) {
      if (!volumes.take(v, std::chrono::milliseconds(100))) continue;
      const detect::Detection& d = det.detect(v.vol);
      const detect::FilteredPose fp = filter.update(d, static_cast<double>(v.taken_mono_ns) * 1e-9);
      p.valid = fp.valid;
      p.T_i_m = fp.pose.T_i_m;
      p.T_i_m.translation() += v.offset_mm;
      p.tip_mm = fp.pose.tip_mm + v.offset_mm;
      p.axis = fp.pose.axis;
      p.taken_mono_ns = v.taken_mono_ns;
      p.stamp_rt_ns = v.stamp_rt_ns;
      p.seq = ++seq;
      {
        std::lock_guard<std::mutex> lock(send_m);
        to_send = p;
      }
      poses.put(p);
    }
  });

  // Control loop (this thread).
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  world::ServoOptions so;
  so.gain = opt.gain;
  so.waypoint_spacing_mm = opt.waypoints_mm;
  so.speed_mm_s = opt.speed_mm_s;
  so.mapping = opt.absolute ? world::Mapping::kAbsolute : world::Mapping::kClosedLoop;
  world::InstrumentServo servo(so, reg.to_from);
  std::size_t ti = 0;
  auto speed_of = [&opt](const Target& t) {
    return t.speed_mm_s >= 0.0 ? t.speed_mm_s : opt.speed_mm_s;
  };
  double speed = speed_of(targets[0]);
  servo.set_speed(speed);
  servo.set_target(targets[0].image_mm);
  const auto t0 = Clock::now();
  auto target_t0 = t0;
  auto next_print = t0 + std::chrono::seconds(1);
  std::FILE* log = opt.log.empty() ? nullptr : std::fopen(opt.log.c_str(), "w");
  if (!opt.log.empty() && log == nullptr)
    std::fprintf(stderr, "cannot write %s\n", opt.log.c_str());
  if (log != nullptr) {
    std::fprintf(log,
                 "t_s,tracked,tip_x,tip_y,tip_z,target_x,target_y,target_z,error_mm,"
                 "goal_x,goal_y,goal_z,latency_sent_ms,wall_ns,stamp_ns,ctl_tip_x,ctl_tip_y,"
                 "ctl_tip_z\n");
  }
  std::FILE* port_log = opt.port_log.empty() ? nullptr : std::fopen(opt.port_log.c_str(), "w");
  if (!opt.port_log.empty() && port_log == nullptr)
    std::fprintf(stderr, "cannot write %s\n", opt.port_log.c_str());
  if (port_log != nullptr) std::fprintf(port_log, "wall_ns,port_x,port_y,port_z,accepted\n");
  struct StateAt {
    std::int64_t t_ns;
    Eigen::Vector3d tip;
    fw::JointVector q;
  };
  std::deque<StateAt> history;
  std::uint64_t last_states = 0;
  std::vector<double> lat_sent_ms;
  std::vector<double> lat_applied_ms;
  std::deque<std::pair<std::uint32_t, std::int64_t>> in_flight;  // goal id, volume time
  calib::PortEstimator port_est;
  auto next_port = t0 + std::chrono::seconds(2);
  std::uint64_t analysed = 0;
  std::uint64_t tracked = 0;
  std::uint64_t port_updates = 0;
  double last_error = -1.0;
  std::vector<double> final_errors;
  PoseOut p;
  bool done = false;
  while (!g_stop.load() && !done) {
    s.pump();
    if (s.states != last_states) {
      last_states = s.states;
      StateAt st{
          s.state.time_ns,
          {s.state.tip_position_mm[0], s.state.tip_position_mm[1], s.state.tip_position_mm[2]},
          fw::JointVector::Zero()};
      for (std::size_t i = 0; i < s.state.n_joints && i < protocol::kMaxJoints; ++i) {
        st.q[static_cast<Eigen::Index>(i)] = s.state.joint_position[i];
      }
      history.push_back(st);
      while (history.size() > 400) history.pop_front();
      while (!in_flight.empty() && s.state.last_goal_id >= in_flight.front().first) {
        lat_applied_ms.push_back(static_cast<double>(s.state.time_ns - in_flight.front().second) *
                                 1e-6);
        in_flight.pop_front();
      }
    }
    if (s.state.mode == Mode::kFault) {
      std::fprintf(stderr, "sonoservo track live: the controller is in fault; stopping\n");
      break;
    }
    {
      std::lock_guard<std::mutex> lock(targets_m);
      if (igtl_target) {
        // Replaces the current target; its dwell starts again.
        servo.set_target(igtl_target->image_mm);
        std::printf("target from OpenIGTLink %s: (%.1f, %.1f, %.1f)\n", igtl_target_from.c_str(),
                    igtl_target->image_mm.x(), igtl_target->image_mm.y(),
                    igtl_target->image_mm.z());
        std::fflush(stdout);
        igtl_target.reset();
        target_t0 = Clock::now();
      }
    }
    if (poses.take(p, std::chrono::milliseconds(5)) && !history.empty()) {
      ++analysed;
      tracked += p.valid ? 1U : 0U;
      // The robot's tip when the volume was taken.
      const StateAt* at = &history.back();
      for (auto it = history.rbegin(); it != history.rend(); ++it) {
        at = &*it;
        if (it->t_ns <= p.taken_mono_ns) break;
      }
      world::ServoInput in{p.valid, p.tip_mm, at->tip};
      const world::ServoOutput out = servo.update(in);
      const std::array<float, 3> g{
          static_cast<float>(out.valid ? out.goal_robot_mm.x() : at->tip.x()),
          static_cast<float>(out.valid ? out.goal_robot_mm.y() : at->tip.y()),
          static_cast<float>(out.valid ? out.goal_robot_mm.z() : at->tip.z())};
      s.goal(g, out.valid, static_cast<float>(speed), p.taken_mono_ns);
      const double sent_ms = static_cast<double>(session_now_ns() - p.taken_mono_ns) * 1e-6;
      lat_sent_ms.push_back(sent_ms);
      in_flight.emplace_back(s.last_goal_id(), p.taken_mono_ns);
      while (in_flight.size() > 64) in_flight.pop_front();
      if (out.valid) last_error = out.error_image_mm;
      if (kin != nullptr && p.valid) {
        const Eigen::Vector3d wrist = kin->forward(at->q).position_mm;
        port_est.forget(0.999);
        port_est.add({wrist, reg.to_from * p.tip_mm - wrist});
        if (Clock::now() > next_port && port_est.count() >= 25) {
          const calib::PortResult r = port_est.estimate();
          if (r.ok) {
            const float args[3] = {static_cast<float>(r.port_mm.x()),
                                   static_cast<float>(r.port_mm.y()),
                                   static_cast<float>(r.port_mm.z())};
            const bool accepted = s.command(CommandCode::kSetPort, args) == Reason::kNone;
            if (accepted) ++port_updates;
            if (port_log != nullptr) {
              std::fprintf(port_log, "%lld,%.4f,%.4f,%.4f,%d\n",
                           static_cast<long long>(wall_clock_ns()), r.port_mm.x(), r.port_mm.y(),
                           r.port_mm.z(), accepted ? 1 : 0);
              std::fflush(port_log);
            }
            next_port = Clock::now() + std::chrono::seconds(1);
          }
        }
      }
      if (log != nullptr) {
        const double t = std::chrono::duration<double>(Clock::now() - t0).count();
        std::fprintf(
            log,
            "%.3f,%d,%.3f,%.3f,%.3f,%.2f,%.2f,%.2f,%.3f,%.3f,%.3f,%.3f,%.2f,%lld,%lld,%.3f,"
            "%.3f,%.3f\n",
            t, p.valid ? 1 : 0, p.tip_mm.x(), p.tip_mm.y(), p.tip_mm.z(), servo.target().x(),
            servo.target().y(), servo.target().z(), out.error_image_mm, g[0], g[1], g[2], sent_ms,
            static_cast<long long>(wall_clock_ns()), static_cast<long long>(p.stamp_rt_ns),
            at->tip.x(), at->tip.y(), at->tip.z());
        std::fflush(log);
      }
    }
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - target_t0).count() >= targets[ti].dwell_s) {
      final_errors.push_back(last_error);
      // The servo's target: the list's, or the one OpenIGTLink replaced it with.
      std::printf("target %zu (%.1f, %.1f, %.1f): error %.2f mm when the dwell ended\n", ti + 1,
                  servo.target().x(), servo.target().y(), servo.target().z(), last_error);
      std::fflush(stdout);
      if (++ti >= targets.size()) {
        done = opt.duration_s <= 0.0;
        ti = targets.size() - 1;
      } else {
        speed = speed_of(targets[ti]);
        servo.set_speed(speed);
        servo.set_target(targets[ti].image_mm);
      }
      target_t0 = now;
    }
    if (opt.duration_s > 0.0 && std::chrono::duration<double>(now - t0).count() >= opt.duration_s) {
      done = true;
    }
    if (!opt.quiet && now >= next_print) {
      next_print += std::chrono::seconds(1);
      std::printf(
          "  %5.1f s  target %zu/%zu  error %6.2f mm  tracked %llu/%llu  dropped %llu  "
          "mode %s\n",
          std::chrono::duration<double>(now - t0).count(), ti + 1, targets.size(), last_error,
          static_cast<unsigned long long>(tracked), static_cast<unsigned long long>(analysed),
          static_cast<unsigned long long>(volumes.dropped()), protocol::to_string(s.state.mode));
      std::fflush(stdout);
    }
  }
  running.store(false);
  volumes.close();
  poses.close();
  acq.join();
  ana.join();
  if (log != nullptr) std::fclose(log);
  if (port_log != nullptr) std::fclose(port_log);
  s.command(CommandCode::kStop);
  if (!opt.keep_enabled) s.command(CommandCode::kShutdown);
  std::printf(
      "track live: %llu volumes analysed (%llu tracked), %llu dropped before analysis, "
      "%llu port updates; OpenIGTLink: %llu unknown, %llu malformed or unsupported, %llu "
      "disconnects\n",
      static_cast<unsigned long long>(analysed), static_cast<unsigned long long>(tracked),
      static_cast<unsigned long long>(volumes.dropped()),
      static_cast<unsigned long long>(port_updates),
      static_cast<unsigned long long>(igtl_unknown.load()),
      static_cast<unsigned long long>(igtl_malformed.load()),
      static_cast<unsigned long long>(igtl_disconnects.load()));
  std::printf(
      "latency volume → GOAL sent: median %.1f ms, p95 %.1f ms; → applied by the "
      "controller: median %.1f ms, p95 %.1f ms (STATE-rate resolution)\n",
      percentile(lat_sent_ms, 50), percentile(lat_sent_ms, 95), percentile(lat_applied_ms, 50),
      percentile(lat_applied_ms, 95));
  const bool reached = !final_errors.empty() && final_errors.back() >= 0.0;
  return g_stop.load() ? 1 : (reached ? 0 : 1);
}

}  // namespace sonoservo::host
