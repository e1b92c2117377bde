#include "cli/track_follow.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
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
#include "cli/accuracy_stats.hpp"
#include "cli/bounded_queue.hpp"
#include "cli/host_port.hpp"
#include "cli/latest_slot.hpp"
#include "cli/session_client.hpp"
#include "cli/session_startup.hpp"
#include "cli/track_follow_summary.hpp"
#include "igtl/client.hpp"
#include "igtl/messages.hpp"
#include "igtl/server.hpp"
#include "kinematics/factory.hpp"
#include "link/host_link.hpp"
#include "safety/workspace.hpp"
#include "sonoservo/protocol/describe.hpp"
#include "sonoservo/protocol/mac.hpp"
#include "sonoservo/protocol_io/keyfile.hpp"
#include "world/bmode_align.hpp"
#include "world/bmode_image.hpp"
#include "world/ept_follow.hpp"
#include "world/probe_follow.hpp"

#ifndef SONOSERVO_ARM_BOARD
#define SONOSERVO_ARM_BOARD "boards/arm5.yaml"
#endif

namespace sonoservo::host {

namespace {

using Clock = std::chrono::steady_clock;
using protocol::CommandCode;
using protocol::Mode;
using world::Iso;

std::atomic<bool> g_stop{false};
void on_signal(int /*sig*/) {
  g_stop.store(true);
}

int fail(const std::string& msg, int code = 1) {
  std::fprintf(stderr, "sonoservo track follow: %s\n", msg.c_str());
  return code;
}

// One marker pose from the tracker and when it was measured.
struct MarkerFrame {
  Iso T_T_M = Iso::Identity();
  std::int64_t taken_mono_ns = 0;
  std::uint64_t seq = 0;
};

// One energy reading and when it was taken (session clock).
struct EnergyReading {
  double value = 0.0;
  std::int64_t taken_mono_ns = 0;
};

// One image pair's dots (lateral x, axial z [mm], each in its probe's image) and when both
// images were taken (session clock).
struct DotPair {
  std::vector<world::BmodeDot> robot;
  std::vector<world::BmodeDot> freehand;
  std::int64_t taken_mono_ns = 0;
};

std::vector<world::BmodeDot> dots_of(const igtl::PointMsg& m) {
  std::vector<world::BmodeDot> d;
  d.reserve(m.points.size());
  for (const igtl::PointMsg::Point& p : m.points)
    d.emplace_back(p.position_mm.x(), p.position_mm.z());
  return d;
}

const char* phase_name(world::EptFollower::Phase p) {
  switch (p) {
    case world::EptFollower::Phase::kWaiting:
      return "waiting for the probe to be still";
    case world::EptFollower::Phase::kScanning:
      return "scanning";
    case world::EptFollower::Phase::kDone:
      return "done";
    case world::EptFollower::Phase::kGaveUp:
      return "gave up";
  }
  return "?";
}

}  // namespace

int run_track_follow(const TrackFollowOptions& opt) {
  // Options and files first: nothing starts until they are good.
  std::string error;
  protocol_io::Address addr;
  if (!protocol_io::parse_endpoint(opt.controller, protocol::kDefaultPort, addr, error)) {
    return fail("--controller: expected HOST:PORT: " + error, 2);
  }
  if (opt.device.empty() || opt.device.size() > igtl::kMaxDeviceName || opt.ept_device.empty() ||
      opt.ept_device.size() > igtl::kMaxDeviceName ||
      opt.bmode_robot_device == opt.bmode_freehand_device) {
    return fail("--device, --ept-device: an OpenIGTLink device name has 1 to 20 characters", 2);
  }
  if (opt.ept && opt.ept_step_mm > opt.ept_range_mm) {
    return fail("--ept-step must not exceed --ept-range", 2);
  }
  std::string igtl_host;
  int igtl_port = 0;
  if (opt.igtl_listen < 0 && !split_host_port(opt.igtl, igtl_host, igtl_port)) {
    return fail("--igtl: expected HOST:PORT, got '" + opt.igtl + "'", 2);
  }
  calib::FrameGraph graph;
  {
    std::ifstream f(opt.calibration);
    if (!f) return fail(opt.calibration + ": cannot open");
    std::stringstream ss;
    ss << f.rdbuf();
    if (!calib::from_yaml(ss.str(), opt.calibration, graph, error)) return fail(error);
  }
  world::FollowChain chain;
  if (!world::follow_chain_from_graph(graph, chain, error)) {
    return fail(opt.calibration + ": " + error);
  }
  const std::string board_path = opt.board.empty() ? SONOSERVO_ARM_BOARD : opt.board;
  fw::Board board;
  if (!fw::load_board(board_path, board, error)) return fail(error);
  // The chain's goal is the robot probe's tool point; a port robot servos an instrument tip
  // through its port instead (and its workspace bounds the wrist, not the tip).
  if (board.port.enabled) {
    return fail(board_path + ": probe following needs a robot without a port (use track live)", 2);
  }
  fw::KinematicsStorage kin_storage;
  const fw::Kinematics* kin = fw::make_kinematics(board.kinematics, kin_storage);
  if (kin == nullptr) return fail(board_path + ": kinematics could not be built");
  if (!protocol::crypto_init()) return fail("libsodium failed to initialise");
  protocol::Key key{};
  if (!protocol_io::load_key_file(opt.key, key, error)) return fail(error);

  HostLink link(key, protocol::EndpointConfig{});
  if (!link.open(addr, error)) return fail(error);
  // Refusals and faults are printed even with --quiet (the first of each reason): a refused
  // GOAL can latch a fault that holds the robot for the rest of the run.
  SessionClient s(link, /*quiet=*/false);
  if (!s.wait_for([&link] { return link.endpoint().established(); }, 3.0) ||
      !s.wait_for([&s] { return s.states > 0; }, 2.0)) {
    return fail("no session with the controller at " + opt.controller +
                " (not running, or a different key)");
  }
  if (!bring_up(s, {opt.no_start, true, 20.0}, error)) return fail(error);
  if (!opt.quiet) {
    std::printf(
        "track follow: following %s; position only: the goal is T_GOAL's translation, the "
        "probe's roll about its axis is not controlled (a %zu-joint arm)\n",
        opt.device.c_str(), board.n_joints);
    std::fflush(stdout);
  }

  // Acquisition thread: OpenIGTLink in, the goal pose out.
  LatestSlot<MarkerFrame> frames;
  BoundedQueue<EnergyReading> energy(512);  // 5 s of 100 Hz readings
  BoundedQueue<DotPair> dot_pairs(64);      // 2.5 s of 25 Hz image pairs
  std::mutex send_m;
  std::optional<Iso> goal_to_send;
  std::atomic<bool> running{true};
  std::atomic<std::uint64_t> other_devices{0};
  std::atomic<std::uint64_t> images_in{0};  // B-mode IMAGEs whose dots were extracted
  std::unique_ptr<igtl::Client> client;
  std::unique_ptr<igtl::Server> server;
  if (opt.igtl_listen >= 0) {
    server = std::make_unique<igtl::Server>();
    if (!server->open("0.0.0.0", opt.igtl_listen, error)) return fail(error);
  } else {
    client = std::make_unique<igtl::Client>();
    if (!client->connect(igtl_host, igtl_port, error) && !client->connected() && !opt.quiet) {
      std::printf("OpenIGTLink: %s; retrying\n", error.c_str());
    }
  }
  const std::int64_t rt_minus_mono = wall_clock_ns() - session_now_ns();
  const auto taken = [rt_minus_mono](std::int64_t stamp_rt_ns) {
    return stamp_to_session_ns(stamp_rt_ns, rt_minus_mono);
  };
  std::thread acq([&] {
    std::vector<igtl::Message> inbox;
    std::uint64_t seq = 0;
    DotPair pending;
    std::int64_t robot_stamp = -1;
    std::int64_t freehand_stamp = -2;
    while (running.load()) {
      inbox.clear();
      if (server) {
        server->poll(inbox, 5);
      } else {
        client->poll(inbox, 5);
      }
      for (igtl::Message& m : inbox) {
        MarkerFrame f;
        const std::string* dev = std::visit([](const auto& x) { return &x.device; }, m);
        if (opt.bmode && (*dev == opt.bmode_robot_device || *dev == opt.bmode_freehand_device)) {
          // The two images' dots (POINT, or extracted from IMAGE), paired by their common
          // timestamp.
          const bool robot = *dev == opt.bmode_robot_device;
          std::int64_t stamp = 0;
          if (auto* pm = std::get_if<igtl::PointMsg>(&m)) {
            (robot ? pending.robot : pending.freehand) = dots_of(*pm);
            stamp = pm->timestamp_ns;
          } else if (auto* im = std::get_if<igtl::ImageMsg>(&m)) {
            (robot ? pending.robot : pending.freehand) = world::extract_bmode_dots(
                im->volume, im->T_ref_image.matrix() * im->volume.geometry.T_space_index());
            stamp = im->timestamp_ns;
            images_in.fetch_add(1);
          } else {
            other_devices.fetch_add(1);
            continue;
          }
          (robot ? robot_stamp : freehand_stamp) = stamp;
          if (robot_stamp == freehand_stamp && robot_stamp != 0) {
            pending.taken_mono_ns = taken(robot_stamp);
            dot_pairs.push(std::move(pending));
            pending = {};
            robot_stamp = -1;
            freehand_stamp = -2;
          }
          continue;
        }
        if (auto* sm = std::get_if<igtl::SensorMsg>(&m)) {
          if (opt.ept && sm->device == opt.ept_device && !sm->values.empty()) {
            energy.push({sm->values[0], taken(sm->timestamp_ns)});
          } else {
            other_devices.fetch_add(1);
          }
          continue;
        }
        if (auto* tm = std::get_if<igtl::TransformMsg>(&m)) {
          if (tm->device != opt.device) {
            other_devices.fetch_add(1);
            continue;
          }
          f.T_T_M = tm->T;
          f.taken_mono_ns = taken(tm->timestamp_ns);
        } else if (auto* pm = std::get_if<igtl::PositionMsg>(&m)) {
          if (pm->device != opt.device) {
            other_devices.fetch_add(1);
            continue;
          }
          f.T_T_M = world::iso_of(pm->position_mm, pm->orientation.normalized());
          f.taken_mono_ns = taken(pm->timestamp_ns);
        } else {
          continue;
        }
        if (!f.T_T_M.matrix().allFinite()) continue;
        f.seq = ++seq;
        frames.put(f);
      }
      std::optional<Iso> g;
      {
        std::lock_guard<std::mutex> lock(send_m);
        std::swap(g, goal_to_send);
      }
      if (g) {
        if (server) {
          server->send_transform("GoalToRobotBase", *g, wall_clock_ns());
        } else {
          client->send_transform("GoalToRobotBase", *g, wall_clock_ns());
        }
      }
    }
  });

  // Control loop (this thread).
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  struct StateAt {
    std::int64_t t_ns;
    fw::JointVector q;
  };
  std::deque<StateAt> history;
  std::uint64_t last_states = 0;
  world::GoalFilter filter(opt.alpha, opt.beta, opt.lead_s);
  std::FILE* log = opt.log.empty() ? nullptr : std::fopen(opt.log.c_str(), "w");
  if (!opt.log.empty() && log == nullptr) return fail("cannot write " + opt.log);
  if (log != nullptr) {
    std::fprintf(log, "wall_ns,frame_age_ms,goal_x,goal_y,goal_z,tip_x,tip_y,tip_z,mode\n");
  }
  const auto t0 = Clock::now();
  auto next_print = t0 + std::chrono::seconds(1);
  auto next_invalid = t0;
  std::int64_t last_frame_ns = 0;
  std::vector<double> latency_ms;
  std::uint64_t goals = 0;
  std::uint64_t invalid_goals = 0;
  std::uint64_t lost_events = 0;
  std::uint64_t outside_goals = 0;  // goals outside the workspace, sent as target invalid
  bool was_outside = false;
  bool seen = false;
  Eigen::Vector3d last_sent = Eigen::Vector3d::Zero();  // the last valid goal
  bool have_sent = false;
  MarkerFrame f;
  // The end effector's joints at a session time (the newest STATE not after it).
  const auto q_at = [&history](std::int64_t t_ns) -> const fw::JointVector& {
    const StateAt* at = &history.back();
    for (auto it = history.rbegin(); it != history.rend(); ++it) {
      at = &*it;
      if (it->t_ns <= t_ns) break;
    }
    return at->q;
  };
  world::EptFollowOptions ept_opt;
  ept_opt.scan = {opt.ept_range_mm, opt.ept_step_mm, opt.ept_dwell_s};
  world::EptFollower ept(ept_opt);
  world::EptFollower::Phase ept_phase = ept.phase();
  std::size_t ept_abandoned = 0;
  std::vector<EnergyReading> readings;
  // B-mode alignment: the servo error's reference is the last goal without its lead (the lead
  // makes up the path's lag on purpose), corrections included, brought to the image's time.
  world::BmodeAligner aligner(world::BmodeOptions{});
  std::vector<DotPair> pairs;
  world::BmodeReference ref;  // times in seconds of the session clock
  std::int64_t last_pair_ns = 0;
  std::uint64_t pairs_in = 0;
  double dots_used = 0.0;
  while (!g_stop.load()) {
    s.pump();
    if (s.states != last_states) {
      last_states = s.states;
      StateAt st{s.state.time_ns, fw::JointVector::Zero()};
      for (std::size_t i = 0; i < s.state.n_joints && i < protocol::kMaxJoints; ++i) {
        st.q[static_cast<Eigen::Index>(i)] = s.state.joint_position[i];
      }
      history.push_back(st);
      while (history.size() > 400) history.pop_front();
    }
    if (s.state.mode == Mode::kFault) {
      std::fprintf(stderr, "sonoservo track follow: the controller is in fault; stopping\n");
      break;
    }
    if (opt.ept && !history.empty()) {
      // Each reading with the probe tip where the encoders put it when it was taken.
      energy.drain(readings);
      for (const EnergyReading& r : readings) {
        ept.on_energy(static_cast<double>(r.taken_mono_ns) * 1e-9, r.value,
                      kin->forward(q_at(r.taken_mono_ns)).position_mm);
      }
    }
    if (opt.bmode && !history.empty()) {
      dot_pairs.drain(pairs);
      for (const DotPair& dp : pairs) {
        const double dt =
            last_pair_ns > 0
                ? std::clamp(static_cast<double>(dp.taken_mono_ns - last_pair_ns) * 1e-9, 0.0, 0.2)
                : 0.04;
        last_pair_ns = dp.taken_mono_ns;
        ++pairs_in;
        // Not while the marker is lost, nor during an EPT scan (the robot scans on purpose).
        if (!ref.valid || !seen || ept.phase() == world::EptFollower::Phase::kScanning) continue;
        const fw::ToolPose meas = kin->forward(q_at(dp.taken_mono_ns));
        const Eigen::Matrix3d R_B_P = meas.orientation.toRotationMatrix();
        const world::BmodeAligner::Update u = aligner.update(
            dp.robot, world::predict_robot_dots(dp.freehand, chain.T_F_R),
            ref.servo_error(meas.position_mm, R_B_P, static_cast<double>(dp.taken_mono_ns) * 1e-9),
            dt, ref.goal_probe(R_B_P));
        if (u.used) dots_used += static_cast<double>(u.pairs);
      }
    }
    const std::int64_t now_ns = session_now_ns();
    if (frames.take(f, std::chrono::milliseconds(5)) && !history.empty() &&
        now_ns - f.taken_mono_ns <= static_cast<std::int64_t>(opt.max_age_ms * 1e6)) {
      // The end effector when the tracker took the frame (the tracker rides on it).
      const fw::ToolPose tp = kin->forward(q_at(f.taken_mono_ns));
      const Iso T_GOAL =
          world::goal_pose(world::iso_of(tp.position_mm, tp.orientation), chain, f.T_T_M);
      const double dt = seen && last_frame_ns > 0
                            ? static_cast<double>(f.taken_mono_ns - last_frame_ns) * 1e-9
                            : 0.0;
      Eigen::Vector3d g = filter.update(T_GOAL.translation(), dt);
      // B-mode's correction first: an EPT scan then measures what B-mode left.
      if (opt.bmode) g += T_GOAL.linear() * aligner.correction();
      if (opt.ept) g = ept.on_goal(static_cast<double>(f.taken_mono_ns) * 1e-9, T_GOAL, g);
      ref.set(g, filter.velocity(), opt.lead_s, static_cast<double>(f.taken_mono_ns) * 1e-9,
              T_GOAL.linear());
      ref.valid = ept.phase() != world::EptFollower::Phase::kScanning;
      // The marker seen again far from where the robot held: approach in steps the
      // controller's goal-step limit accepts (it refuses larger jumps between goals).
      if (have_sent) g = world::limit_step(last_sent, g, 0.8 * board.safety.goal_step_max_mm);
      // A goal outside the board's workspace would be refused and latch the workspace fault: the
      // robot would hold until an operator reset it. The follower holds it instead (target
      // invalid, at the robot's tip) until the goal comes back inside.
      const bool inside = fw::contains(board.workspace, g);
      if (!inside) {
        ++outside_goals;
        if (!was_outside) {  // once per excursion
          std::printf(
              "track follow: goal (%.1f, %.1f, %.1f) mm is outside the board's workspace: "
              "the robot holds until it is back inside\n",
              g.x(), g.y(), g.z());
        }
        g = Eigen::Vector3d(s.state.tip_position_mm[0], s.state.tip_position_mm[1],
                            s.state.tip_position_mm[2]);
        ref.valid = false;
      } else {
        last_sent = g;
        have_sent = true;
      }
      was_outside = !inside;
      seen = true;
      last_frame_ns = f.taken_mono_ns;
      s.goal({static_cast<float>(g.x()), static_cast<float>(g.y()), static_cast<float>(g.z())},
             inside, static_cast<float>(opt.speed_mm_s), f.taken_mono_ns);
      ++goals;
      latency_ms.push_back(static_cast<double>(session_now_ns() - f.taken_mono_ns) * 1e-6);
      {
        std::lock_guard<std::mutex> lock(send_m);
        Iso G = T_GOAL;
        G.translation() = g;
        goal_to_send = G;
      }
      if (log != nullptr) {
        std::fprintf(log, "%lld,%.1f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%s\n",
                     static_cast<long long>(wall_clock_ns()),
                     static_cast<double>(now_ns - f.taken_mono_ns) * 1e-6, g.x(), g.y(), g.z(),
                     s.state.tip_position_mm[0], s.state.tip_position_mm[1],
                     s.state.tip_position_mm[2], protocol::to_string(s.state.mode));
      }
    }
    // Marker not seen: target-invalid GOALs at the tracker's pace, and the filter forgets.
    const bool stale =
        !seen || now_ns - last_frame_ns > static_cast<std::int64_t>(opt.max_age_ms * 1e6);
    if (stale && Clock::now() >= next_invalid) {
      if (seen) ++lost_events;
      seen = false;
      filter.reset();
      if (opt.ept) ept.on_lost(static_cast<double>(now_ns) * 1e-9);
      ref.valid = false;
      next_invalid = Clock::now() + std::chrono::milliseconds(50);
      s.goal({s.state.tip_position_mm[0], s.state.tip_position_mm[1], s.state.tip_position_mm[2]},
             false, 0.F, now_ns);
      ++invalid_goals;
    }
    if (opt.ept && (ept.phase() != ept_phase || ept.scans_abandoned() != ept_abandoned)) {
      if (ept.scans_abandoned() != ept_abandoned) {
        std::printf("EPT: scan abandoned: %s\n", ept.last_failure().c_str());
      }
      ept_phase = ept.phase();
      ept_abandoned = ept.scans_abandoned();
      if (ept_phase == world::EptFollower::Phase::kScanning) {
        std::printf("EPT: the freehand probe is still; scanning ±%.1f mm across its beam\n",
                    opt.ept_range_mm);
      } else if (ept_phase == world::EptFollower::Phase::kDone) {
        const Eigen::Vector3d c = ept.result().correction_mm;
        std::printf("EPT: correction (%.2f, %.2f, %.2f) mm (peaks %.2f, %.2f mm across the beam)\n",
                    c.x(), c.y(), c.z(), ept.result().peak_u_mm, ept.result().peak_v_mm);
      } else if (ept_phase == world::EptFollower::Phase::kGaveUp) {
        std::printf("EPT: gave up after %zu abandoned scans\n", ept.scans_abandoned());
      }
      std::fflush(stdout);
    }
    const auto now = Clock::now();
    if (opt.duration_s > 0.0 && std::chrono::duration<double>(now - t0).count() >= opt.duration_s) {
      break;
    }
    if (!opt.quiet && now >= next_print) {
      next_print += std::chrono::seconds(1);
      std::printf(
          "  %5.1f s  marker %s  goals %llu (%llu target-invalid)  dropped %llu  mode %s\n",
          std::chrono::duration<double>(now - t0).count(), seen ? "seen" : "NOT SEEN",
          static_cast<unsigned long long>(goals), static_cast<unsigned long long>(invalid_goals),
          static_cast<unsigned long long>(frames.dropped()), protocol::to_string(s.state.mode));
      std::fflush(stdout);
    }
  }
  running.store(false);
  frames.close();
  acq.join();
  if (log != nullptr) std::fclose(log);
  // The last GOALs may still be in flight: let the controller take them before STOP, or one
  // arriving in STOP's cycle is refused (commands are handled before goals).
  s.wait_for([] { return false; }, 0.05);
  s.command(CommandCode::kStop);
  if (!opt.keep_enabled) s.command(CommandCode::kShutdown);
  const igtl::Counters& c = server ? server->counters() : client->counters();
  FollowSummary sum;
  sum.goals = goals;
  sum.target_invalid = invalid_goals;
  sum.marker_lost = lost_events;
  sum.outside_workspace = outside_goals;
  sum.frames_dropped = frames.dropped();
  sum.other_devices = other_devices.load();
  sum.igtl_unknown = c.unknown;
  sum.igtl_bad = c.malformed + c.unsupported;
  sum.igtl_disconnects = c.disconnects;
  sum.latency_median_ms = percentile(latency_ms, 50);
  sum.latency_p95_ms = percentile(latency_ms, 95);
  sum.refusals = s.nacks;
  if (s.last_nack) sum.last_refusal = protocol::explain(s.last_nack->reason);
  for (const protocol::FaultEvent& ev : s.faults) sum.faults_raised += ev.raised ? 1 : 0;
  const protocol::LoopStats& loop = s.state.loop;
  sum.loop_p50_us = static_cast<double>(loop.period_p50_ns) / 1e3;
  sum.loop_p99_us = static_cast<double>(loop.period_p99_ns) / 1e3;
  sum.loop_max_us = static_cast<double>(loop.period_max_ns) / 1e3;
  sum.overruns = loop.overruns;
  sum.cycles = loop.cycles;
  sum.ept = opt.ept;
  sum.ept_phase = phase_name(ept.phase());
  sum.ept_scans = ept.scans_started();
  sum.ept_abandoned = ept.scans_abandoned();
  sum.ept_readings = ept.readings();
  sum.ept_dropped = energy.dropped();
  if (ept.phase() == world::EptFollower::Phase::kDone) {
    sum.ept_correction_mm = ept.result().correction_mm;
  }
  sum.bmode = opt.bmode;
  sum.bmode_pairs = pairs_in;
  sum.bmode_images = images_in.load();
  sum.bmode_used = aligner.used();
  sum.bmode_dots_per_pair =
      aligner.used() > 0 ? dots_used / static_cast<double>(aligner.used()) : 0.0;
  sum.bmode_dropped = dot_pairs.dropped();
  sum.bmode_correction_mm = aligner.correction();
  print_follow_summary(sum);
  if (!opt.summary.empty() && !write_follow_summary(opt.summary, sum, error)) {
    std::fprintf(stderr, "sonoservo track follow: %s\n", error.c_str());
    return 1;
  }
  return g_stop.load() ? 1 : (goals > 0 ? 0 : 1);
}

}  // namespace sonoservo::host
