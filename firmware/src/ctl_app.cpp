#include "ctl_app.hpp"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <fstream>

#include "board/board_loader.hpp"
#include "ctl_loop.hpp"
#include "rt/loop_clock.hpp"
#include "rt/rt_setup.hpp"
#include "sonoservo/protocol/describe.hpp"
#include "sonoservo/protocol/mac.hpp"
#include "sonoservo/protocol_io/keyfile.hpp"

namespace sonoservo::fw {
namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int /*sig*/) {
  g_stop = 1;
}

bool write_port_file(const std::string& path, std::uint16_t port) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!(f << port << "\n")) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

}  // namespace

int run_controller(const CtlOptions& opt) {
  if (!protocol::crypto_init()) {
    std::fprintf(stderr, "sonoservo-ctl: libsodium failed to initialise\n");
    return 1;
  }
  protocol::Key key{};
  std::string error;
  if (!protocol_io::load_key_file(opt.key_path, key, error)) {
    std::fprintf(stderr, "sonoservo-ctl: %s\n", error.c_str());
    return 2;
  }
  protocol_io::Address listen;
  if (!protocol_io::parse_endpoint(opt.listen, protocol::kDefaultPort, listen, error)) {
    std::fprintf(stderr, "sonoservo-ctl: --listen: %s\n", error.c_str());
    return 2;
  }
  Board board;
  if (!load_board(opt.board_path, board, error)) {
    std::fprintf(stderr, "sonoservo-ctl: %s\n", error.c_str());
    return 2;
  }
  if (opt.period_ns > 0) board.period_ns = opt.period_ns;
  if (opt.bus == "sim") {
    if (!board.has_sim) {
      std::fprintf(stderr,
                   "sonoservo-ctl: --bus sim: board '%s' has no simulation parameters on every "
                   "joint (joints[i].sim)\n",
                   std::string(board.name.view()).c_str());
      return 2;
    }
    board.bus = BusType::kSim;
  } else if (opt.bus == "canopen") {
    board.bus = BusType::kCanopen;
  } else if (opt.bus == "modbus") {
    board.bus = BusType::kModbus;
  }
  if (!opt.can_spec.empty() && board.bus != BusType::kCanopen) {
    std::fprintf(stderr,
                 "sonoservo-ctl: --can needs the CANopen bus (board bus or --bus canopen)\n");
    return 2;
  }
  if (!opt.modbus.empty() && board.bus != BusType::kModbus) {
    std::fprintf(stderr,
                 "sonoservo-ctl: --modbus needs the Modbus bus (board bus or --bus modbus)\n");
    return 2;
  }
  if (!opt.sim_truth_path.empty() && board.bus != BusType::kSim) {
    std::fprintf(stderr,
                 "sonoservo-ctl: --sim-truth needs the simulated joints (--bus sim or a board "
                 "with bus: sim): real drives have no true state to publish\n");
    return 2;
  }
  if (opt.overrun_limit > 0)
    board.overrun.max_consecutive = static_cast<std::uint32_t>(opt.overrun_limit);
  CtlLoopConfig lcfg;
  lcfg.state_hz = opt.state_hz;
  lcfg.bus.can_spec = opt.can_spec;
  lcfg.bus.can_log = opt.can_log;
  lcfg.bus.modbus = opt.modbus;
  // Below the loop, so the loop always preempts it; not real-time when the loop is not.
  lcfg.bus.io_priority = opt.io_priority >= 0 ? opt.io_priority : std::max(opt.rt_priority - 1, 0);
  if (opt.rt_priority > 0 && lcfg.bus.io_priority >= opt.rt_priority) {
    std::fprintf(stderr,
                 "sonoservo-ctl: --io-priority %d must be below --rt-priority %d: the bus I/O "
                 "thread must never delay the loop\n",
                 lcfg.bus.io_priority, opt.rt_priority);
    return 2;
  }
  if (opt.rt_priority == 0 && lcfg.bus.io_priority > 0) {
    std::fprintf(stderr,
                 "sonoservo-ctl: --io-priority %d without --rt-priority: the bus I/O thread "
                 "would preempt the loop\n",
                 lcfg.bus.io_priority);
    return 2;
  }
  CtlLoop loop(key, board, lcfg);
  if (!loop.ok()) {
    std::fprintf(stderr, "sonoservo-ctl: %s\n", loop.error().c_str());
    return 2;
  }
  if (!loop.bus_warnings().empty()) {
    std::size_t at = 0;
    const std::string& w = loop.bus_warnings();
    while (at < w.size()) {
      std::size_t end = w.find('\n', at);
      if (end == std::string::npos) end = w.size();
      std::fprintf(stderr, "sonoservo-ctl: warning: %s\n", w.substr(at, end - at).c_str());
      at = end + 1;
    }
  }
  if (!loop.open(listen, error)) {
    std::fprintf(stderr, "sonoservo-ctl: %s\n", error.c_str());
    return 1;
  }
  for (const auto& spec : opt.inputs) {
    if (!loop.inputs().add(spec, LoopClock::now_ns(), error)) {
      std::fprintf(stderr, "sonoservo-ctl: --input %s: %s\n", spec.c_str(), error.c_str());
      return 2;
    }
  }
  if (loop.inputs().force() != nullptr && !(board.safety.force_threshold_n > 0.0)) {
    std::fprintf(stderr,
                 "sonoservo-ctl: --input: a force source is given but board '%s' sets no "
                 "safety.force_threshold_n\n",
                 std::string(board.name.view()).c_str());
    return 2;
  }
  if (!opt.sim_truth_path.empty()) {
    if (!loop.open_sim_truth(opt.sim_truth_path, error)) {
      std::fprintf(stderr, "sonoservo-ctl: --sim-truth: %s\n", error.c_str());
      return 1;
    }
    if (!loop.sim_truth().on_tmpfs())
      std::fprintf(stderr,
                   "sonoservo-ctl: warning: --sim-truth %s is not on a tmpfs (e.g. /dev/shm): "
                   "the loop may take page faults when the kernel writes it back\n",
                   opt.sim_truth_path.c_str());
  }
  ControllerLink& link = loop.link();
  // The telemetry thread starts before the real-time set-up, so it is created SCHED_OTHER and
  // unpinned (it also sets that explicitly); its rings are allocated here, before the loop.
  telemetry::TelemetryWriterConfig tcfg;
  tcfg.telemetry_path = opt.telemetry_path;
  tcfg.log_path = opt.log_path;
  tcfg.layout.n_joints = board.n_joints;
  for (std::size_t i = 0; i < board.n_joints; ++i) {
    tcfg.layout.unit[i] = board.joints[i].type == JointType::kPrismatic
                              ? telemetry::JointUnit::kMillimetre
                              : telemetry::JointUnit::kRadian;
  }
  tcfg.avoid_cpu = opt.cpu;
  telemetry::TelemetryWriter tel(tcfg);
  // A real bus's fault sentences ("joint 1 'y' (node 2): no heartbeat for 21 ms") reach stderr
  // through the writer thread, so it runs with a real bus even without files.
  const bool telemetry_on =
      !opt.telemetry_path.empty() || !opt.log_path.empty() || board.bus != BusType::kSim;
  if (telemetry_on) {
    if (!tel.open(error) || !tel.start(error)) {
      std::fprintf(stderr, "sonoservo-ctl: %s\n", error.c_str());
      return 1;
    }
    loop.attach_telemetry(tel, opt.telemetry_path.empty() ? 0.0 : opt.telemetry_hz);
  }
  if (!opt.port_file.empty() && !write_port_file(opt.port_file, link.local_port())) {
    std::fprintf(stderr, "sonoservo-ctl: cannot write port file '%s'\n", opt.port_file.c_str());
    return 1;
  }
  RtRequest rtreq;
  rtreq.priority = opt.rt_priority;
  rtreq.cpu = opt.cpu;
  const RtReport rt = apply_rt(rtreq);
  for (const auto& w : rt.warnings) std::fprintf(stderr, "sonoservo-ctl: warning: %s\n", w.c_str());
  // A bus I/O thread that could not be made real-time counts too (its warning was printed).
  if (opt.require_rt && (!rt.complete(rtreq) || loop.bus_io_priority_refused())) {
    std::fprintf(stderr, "sonoservo-ctl: --require-rt given and real-time set-up is incomplete\n");
    return 3;
  }
  if (!opt.quiet) {
    std::fprintf(stderr,
                 "sonoservo-ctl: board %s (%zu joints, %s), listening on UDP port %u, "
                 "period %lld us, key %s, %s\n",
                 std::string(board.name.view()).c_str(), board.n_joints,
                 loop.bus_description().c_str(), link.local_port(),
                 static_cast<long long>(board.period_ns / 1000),
                 protocol_io::key_fingerprint(key).c_str(),
                 rt.scheduler_set ? "SCHED_FIFO" : "not real-time");
    if (!loop.inputs().description().empty())
      std::fprintf(stderr, "%s", loop.inputs().description().c_str());
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  LoopClock clock(board.period_ns);
  clock.start();
  const std::int64_t t0 = LoopClock::now_ns();
  if (telemetry_on)
    tel.log(telemetry::event::startup(t0, board.n_joints, board.period_ns, rt.scheduler_set));
  while (g_stop == 0) {
    bool overrun = false;
    const std::int64_t deadline = clock.deadline_ns();
    const std::int64_t now = clock.wait(overrun);
    if (opt.duration_s > 0 && static_cast<double>(now - t0) * 1e-9 > opt.duration_s) break;
    loop.cycle(now, overrun, now - deadline);
  }
  loop.shutdown_bus();
  if (telemetry_on) {
    const auto l = loop.stats().snapshot();
    tel.log(telemetry::event::shutdown(LoopClock::now_ns(), l.cycles, l.overruns));
    const telemetry::TelemetryStats ts = tel.stop();
    if (!opt.quiet || !ts.error.empty())
      std::fprintf(stderr, "sonoservo-ctl: %s\n", telemetry::summary(ts).c_str());
  }
  if (!opt.quiet) {
    const auto& c = link.endpoint().counters();
    const auto l = loop.stats().snapshot();
    const std::uint64_t malformed = c.rx_malformed();
    std::fprintf(stderr,
                 "sonoservo-ctl: stopped after %llu cycles, %u overruns, %llu late cycles whose "
                 "motion step was bounded (%.1f ms of motion time lost); rx %llu accepted, %llu "
                 "bad mac, %llu replay, %llu no-session, %llu malformed; kernel dropped %llu on "
                 "the listen socket, %llu on the session socket\n",
                 static_cast<unsigned long long>(l.cycles), l.overruns,
                 static_cast<unsigned long long>(loop.controller().late_steps()),
                 static_cast<double>(loop.controller().late_time_ns()) * 1e-6,
                 static_cast<unsigned long long>(c.rx_accepted),
                 static_cast<unsigned long long>(c.rx_bad_mac),
                 static_cast<unsigned long long>(c.rx_replay),
                 static_cast<unsigned long long>(c.rx_no_session),
                 static_cast<unsigned long long>(malformed),
                 static_cast<unsigned long long>(link.listen_queue_drops()),
                 static_cast<unsigned long long>(link.session_queue_drops()));
    const std::string bus = loop.bus_summary();
    if (!bus.empty()) std::fprintf(stderr, "sonoservo-ctl: %s\n", bus.c_str());
  }
  return 0;
}

}  // namespace sonoservo::fw
