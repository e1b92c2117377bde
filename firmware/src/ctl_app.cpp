#include "ctl_app.hpp"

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
  if (opt.overrun_limit > 0)
    board.overrun.max_consecutive = static_cast<std::uint32_t>(opt.overrun_limit);
  CtlLoopConfig lcfg;
  lcfg.state_hz = opt.state_hz;
  CtlLoop loop(key, board, lcfg);
  if (!loop.ok()) {
    std::fprintf(stderr, "sonoservo-ctl: %s\n", loop.error().c_str());
    return 2;
  }
  if (!loop.open(listen, error)) {
    std::fprintf(stderr, "sonoservo-ctl: %s\n", error.c_str());
    return 1;
  }
  ControllerLink& link = loop.link();
  if (!opt.port_file.empty() && !write_port_file(opt.port_file, link.local_port())) {
    std::fprintf(stderr, "sonoservo-ctl: cannot write port file '%s'\n", opt.port_file.c_str());
    return 1;
  }
  RtRequest rtreq;
  rtreq.priority = opt.rt_priority;
  rtreq.cpu = opt.cpu;
  const RtReport rt = apply_rt(rtreq);
  for (const auto& w : rt.warnings) std::fprintf(stderr, "sonoservo-ctl: warning: %s\n", w.c_str());
  if (opt.require_rt && !rt.complete(rtreq)) {
    std::fprintf(stderr, "sonoservo-ctl: --require-rt given and real-time set-up is incomplete\n");
    return 3;
  }
  if (!opt.quiet) {
    std::fprintf(stderr,
                 "sonoservo-ctl: board %s (%zu joints, simulated bus), listening on UDP port %u, "
                 "period %lld us, key %s, %s\n",
                 std::string(board.name.view()).c_str(), board.n_joints, link.local_port(),
                 static_cast<long long>(board.period_ns / 1000),
                 protocol_io::key_fingerprint(key).c_str(),
                 rt.scheduler_set ? "SCHED_FIFO" : "not real-time");
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  LoopClock clock(board.period_ns);
  clock.start();
  const std::int64_t t0 = LoopClock::now_ns();
  while (g_stop == 0) {
    bool overrun = false;
    const std::int64_t now = clock.wait(overrun);
    if (opt.duration_s > 0 && static_cast<double>(now - t0) * 1e-9 > opt.duration_s) break;
    loop.cycle(now, overrun);
  }
  if (!opt.quiet) {
    const auto& c = link.endpoint().counters();
    const auto l = loop.stats().snapshot();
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
