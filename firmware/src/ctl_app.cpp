#include "ctl_app.hpp"

#include <csignal>
#include <cstdio>
#include <fstream>

#include "app/period_stats.hpp"
#include "app/point_controller.hpp"
#include "link/controller_link.hpp"
#include "rt/loop_clock.hpp"
#include "sonoservo/protocol/describe.hpp"
#include "sonoservo/protocol/mac.hpp"
#include "sonoservo/protocol_io/keyfile.hpp"

namespace sonoservo::fw {
namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int /*sig*/) {
  g_stop = 1;
}

constexpr std::size_t kMaxFramesPerCycle = 32;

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
  protocol::EndpointConfig ecfg;
  ecfg.n_joints = 3;
  ControllerLink link(key, ecfg);
  if (!link.open(listen, error)) {
    std::fprintf(stderr, "sonoservo-ctl: %s\n", error.c_str());
    return 1;
  }
  if (!opt.port_file.empty() && !write_port_file(opt.port_file, link.local_port())) {
    std::fprintf(stderr, "sonoservo-ctl: cannot write port file '%s'\n", opt.port_file.c_str());
    return 1;
  }
  if (!opt.quiet) {
    std::fprintf(stderr,
                 "sonoservo-ctl: listening on UDP port %u, period %lld us, key %s "
                 "(point-robot stand-in controller)\n",
                 link.local_port(), static_cast<long long>(opt.period_ns / 1000),
                 protocol_io::key_fingerprint(key).c_str());
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  PointController ctl;
  PeriodStats stats;
  Inbox inbox;
  LoopClock clock(opt.period_ns);
  const auto state_every = static_cast<std::int64_t>(opt.state_hz > 0 ? 1e9 / opt.state_hz : 1e18);
  clock.start();
  const std::int64_t t0 = LoopClock::now_ns();
  std::int64_t prev = t0;
  std::int64_t next_state = t0;
  std::int64_t next_roll = t0 + 1'000'000'000;
  std::uint32_t reported_faults = 0;
  const double dt = static_cast<double>(opt.period_ns) * 1e-9;

  while (g_stop == 0) {
    bool overrun = false;
    const std::int64_t now = clock.wait(overrun);
    stats.add(now - prev, overrun);
    prev = now;
    if (opt.duration_s > 0 && static_cast<double>(now - t0) * 1e-9 > opt.duration_s) break;

    inbox.clear();
    link.receive(now, inbox, kMaxFramesPerCycle);
    if (inbox.session_opened) ctl.on_session_opened();
    for (std::size_t i = 0; i < inbox.n_commands; ++i) {
      const protocol::Command& c = inbox.commands[i];
      const CommandOutcome out = ctl.on_command(c, now);
      if (out.ok()) {
        protocol::Ack a;
        a.request_id = c.request_id;
        a.ref_seq = inbox.command_seq[i];
        a.ref_type = protocol::MsgType::kCommand;
        a.command = static_cast<std::uint8_t>(c.code);
        a.mode = ctl.mode();
        link.send(a, now);
        if (c.code == protocol::CommandCode::kGetState) next_state = now;
      } else {
        protocol::Nack n;
        n.request_id = c.request_id;
        n.ref_seq = inbox.command_seq[i];
        n.ref_session = link.endpoint().session_id();
        n.ref_type = static_cast<std::uint8_t>(protocol::MsgType::kCommand);
        n.command = static_cast<std::uint8_t>(c.code);
        n.reason = out.reason;
        link.send(n, now);
      }
    }
    if (inbox.has_goal) {
      const protocol::Reason r = ctl.on_goal(inbox.goal, now);
      if (r != protocol::Reason::kNone) {
        protocol::Nack n;
        n.request_id = inbox.goal.goal_id;
        n.ref_seq = inbox.goal_seq;
        n.ref_session = link.endpoint().session_id();
        n.ref_type = static_cast<std::uint8_t>(protocol::MsgType::kGoal);
        n.reason = r;
        link.send(n, now);
      }
    }
    ctl.step(now, dt, link.endpoint().last_rx_ns());
    link.endpoint().set_status(static_cast<std::uint8_t>(ctl.mode()));

    const std::uint32_t faults = ctl.faults();
    if (faults != reported_faults) {
      for (std::uint8_t bit = 0; bit < protocol::kFaultCodeCount; ++bit) {
        const std::uint32_t m = 1U << bit;
        if (((faults ^ reported_faults) & m) == 0) continue;
        protocol::FaultEvent e;
        e.time_ns = now;
        e.active_faults = faults;
        e.code = static_cast<protocol::FaultCode>(bit);
        e.raised = (faults & m) != 0;
        // The stand-in controller's reactions: a dead link stops and disables, the rest hold.
        e.reaction = e.code == protocol::FaultCode::kLinkDead ? protocol::Reaction::kDisable
                                                              : protocol::Reaction::kHold;
        link.send(e, now);
      }
      reported_faults = faults;
    }
    if (now >= next_state) {
      protocol::State s = ctl.state(now);
      s.loop = stats.snapshot();
      link.send(s, now);
      next_state = now + state_every;
    }
    link.tick(now);
    if (now >= next_roll) {
      stats.roll_window();
      next_roll = now + 1'000'000'000;
    }
  }
  if (!opt.quiet) {
    const auto& c = link.endpoint().counters();
    const auto l = stats.snapshot();
    const std::uint64_t malformed = c.rx_short + c.rx_long + c.rx_bad_magic + c.rx_bad_version +
                                    c.rx_bad_length + c.rx_bad_field;
    std::fprintf(stderr,
                 "sonoservo-ctl: stopped after %llu cycles, %u overruns; rx %llu accepted, %llu "
                 "bad mac, %llu replay, %llu no-session, %llu malformed\n",
                 static_cast<unsigned long long>(l.cycles), l.overruns,
                 static_cast<unsigned long long>(c.rx_accepted),
                 static_cast<unsigned long long>(c.rx_bad_mac),
                 static_cast<unsigned long long>(c.rx_replay),
                 static_cast<unsigned long long>(c.rx_no_session),
                 static_cast<unsigned long long>(malformed));
  }
  return 0;
}

}  // namespace sonoservo::fw
