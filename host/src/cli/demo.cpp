#include "cli/demo.hpp"

#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <vector>

#include "cli/session_client.hpp"
#include "cli/spawn.hpp"
#include "link/host_link.hpp"
#include "sonoservo/protocol/describe.hpp"
#include "sonoservo/protocol/mac.hpp"
#include "sonoservo/protocol_io/keyfile.hpp"

namespace sonoservo::host {
namespace {

using namespace protocol;
namespace fs = std::filesystem;

std::int64_t now_ns() {
  return session_now_ns();
}

bool g_quiet = false;

// Progress output, silenced by --quiet.
[[gnu::format(printf, 1, 2)]] void say(const char* fmt, ...) {
  if (g_quiet) return;
  va_list ap;
  va_start(ap, fmt);
  std::vprintf(fmt, ap);  // NOLINT(clang-analyzer-valist.Uninitialized): va_start above
  va_end(ap);
  std::fflush(stdout);
}

double distance(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < 3; ++i) s += (a[i] - b[i]) * static_cast<double>(a[i] - b[i]);
  return std::sqrt(s);
}

struct Step {
  const char* what;
  bool ok;
};

}  // namespace

int run_demo(const DemoOptions& opt) {
  g_quiet = opt.quiet;
  if (!crypto_init()) {
    std::fprintf(stderr, "sonoservo demo: libsodium failed to initialise\n");
    return 1;
  }
  const std::string ctl = opt.ctl_path.empty() ? executable_dir() + "/sonoservo-ctl" : opt.ctl_path;
  char tmpl[] = "/tmp/sonoservo-demo-XXXXXX";
  if (::mkdtemp(tmpl) == nullptr) {
    std::perror("sonoservo demo: mkdtemp");
    return 1;
  }
  const fs::path dir(tmpl);
  struct Cleanup {
    fs::path d;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(d, ec);
    }
  } cleanup{dir};

  Key key{};
  random_bytes(key);
  std::string error;
  const std::string key_path = (dir / "link.key").string();
  const std::string port_path = (dir / "port").string();
  if (!protocol_io::write_key_file(key_path, key, false, error)) {
    std::fprintf(stderr, "sonoservo demo: %s\n", error.c_str());
    return 1;
  }
  ChildProcess child;
  // The demo runs on whatever machine it is given, usually not a real-time one: ask for
  // SCHED_FIFO (granted to root; a warning otherwise) and tolerate longer runs of missed
  // deadlines than a deployment would (the board's default is 3).
  std::vector<std::string> argv = {
      ctl,       "--key",   key_path,        "--listen", "127.0.0.1:0",     "--port-file",
      port_path, "--quiet", "--rt-priority", "10",       "--overrun-limit", "50"};
  argv.insert(argv.end(), opt.ctl_args.begin(), opt.ctl_args.end());
  if (!child.start(argv, error)) {
    std::fprintf(stderr, "sonoservo demo: %s\n", error.c_str());
    return 1;
  }
  int port = 0;
  for (int i = 0; i < 500 && port == 0; ++i) {  // up to 5 s
    std::ifstream f(port_path);
    if (!(f >> port)) port = 0;
    if (port == 0) {
      if (!child.running()) break;
      ::usleep(10'000);
    }
  }
  if (port == 0) {
    std::fprintf(stderr, "sonoservo demo: %s did not start (no port file)\n", ctl.c_str());
    return 1;
  }
  say("controller %s started (pid %d), UDP 127.0.0.1:%d, key fingerprint %s\n", ctl.c_str(),
      child.pid(), port, protocol_io::key_fingerprint(key).c_str());

  protocol_io::Address addr;
  HostLink link(key, EndpointConfig{});
  if (!protocol_io::resolve("127.0.0.1", static_cast<std::uint16_t>(port), addr, error) ||
      !link.open(addr, error)) {
    std::fprintf(stderr, "sonoservo demo: %s\n", error.c_str());
    return 1;
  }
  SessionClient s(link, opt.quiet);
  std::vector<Step> steps;
  auto check = [&steps](const char* what, bool ok) {
    steps.push_back({what, ok});
    say("  [%s] %s\n", ok ? " ok " : "FAIL", what);
    return ok;
  };

  check("authenticated session opened",
        s.wait_for([&link] { return link.endpoint().established(); }, 3.0) &&
            s.wait_for([&s] { return s.states > 0; }, 2.0));
  check("startup acknowledged", s.command(CommandCode::kStartup) == Reason::kNone);
  check("drives enabled", s.wait_for([&s] { return s.state.mode == Mode::kIdle; }, 3.0));
  check("home acknowledged", s.command(CommandCode::kHome) == Reason::kNone);
  // Homed flag and idle: a STATE sent before the HOME took effect says idle too.
  check("robot homed and idle", s.wait_for(
                                    [&s] {
                                      return s.state.mode == Mode::kIdle &&
                                             (s.state.flags & state_flags::kHomed) != 0;
                                    },
                                    8.0));
  check("follow acknowledged", s.command(CommandCode::kFollow) == Reason::kNone);

  // Targets in the robot base frame [mm], visited in turn like the servoing paper's runs.
  // Successive targets are < 50 mm apart: the sim3 board refuses larger jumps between goals.
  const std::array<std::array<float, 3>, 5> targets{{{20.F, 10.F, 110.F},
                                                     {-15.F, 20.F, 95.F},
                                                     {-10.F, -15.F, 125.F},
                                                     {25.F, -20.F, 115.F},
                                                     {0.F, 0.F, 100.F}}};
  const auto goal_period = static_cast<std::int64_t>(1e9 / opt.goal_rate_hz);
  std::vector<double> final_errors;
  auto stream = [&](const std::array<float, 3>& p, bool valid, double seconds) {
    const std::int64_t end = now_ns() + static_cast<std::int64_t>(seconds * 1e9);
    std::int64_t next = 0;
    while (now_ns() < end) {
      if (now_ns() >= next) {
        s.goal(p, valid);
        next = now_ns() + goal_period;
      }
      s.pump();
      link.wait(1);
    }
  };
  for (std::size_t i = 0; i < targets.size(); ++i) {
    stream(targets[i], true, opt.dwell_s);
    const double err = distance(s.state.tip_position_mm, targets[i]);
    final_errors.push_back(err);
    say("  target %zu (%6.1f %6.1f %6.1f) mm: tip error %.3f mm, mode %s\n", i + 1,
        static_cast<double>(targets[i][0]), static_cast<double>(targets[i][1]),
        static_cast<double>(targets[i][2]), err, to_string(s.state.mode));
  }
  double worst = 0.0;
  for (double e : final_errors) worst = std::max(worst, e);
  check("every target reached within 0.5 mm", worst < 0.5);

  // Marker lost: the host flags the target invalid while pointing somewhere else; the robot
  // must hold where it is.
  const auto before = s.state.tip_position_mm;
  stream({60.F, 60.F, 200.F}, false, 0.5);
  check("marker lost: robot holds (moved < 0.5 mm, mode holding)",
        distance(before, s.state.tip_position_mm) < 0.5 && s.state.mode == Mode::kHolding);
  stream(targets[0], true, opt.dwell_s);
  check("marker back: following resumes and reaches the target",
        distance(s.state.tip_position_mm, targets[0]) < 0.5);

  // Out of the workspace: refused with a reason, the robot holds.
  const auto held = s.state.tip_position_mm;
  s.nack_reasons = 0;
  stream({0.F, 0.F, 900.F}, true, 0.3);
  check("out-of-workspace goal refused and robot holds",
        (s.nack_reasons & (1ULL << static_cast<unsigned>(Reason::kOutsideWorkspace))) != 0 &&
            s.state.mode == Mode::kHolding && distance(held, s.state.tip_position_mm) < 0.5);
  check("fault reset acknowledged", s.command(CommandCode::kFaultReset) == Reason::kNone);

  // Watchdogs: the host stops sending anything while the robot follows.
  auto has = [&s](FaultCode f) {
    return (s.state.active_faults & (1U << static_cast<unsigned>(f))) != 0;
  };
  check("follow again", s.command(CommandCode::kFollow) == Reason::kNone);
  stream(targets[0], true, 0.3);
  s.go_silent(0.25);
  check("host silent 250 ms: robot holds (link-lost)",
        s.state.mode == Mode::kHolding && has(FaultCode::kLinkLost));
  s.go_silent(0.45);
  check("host silent 700 ms: controlled stop, drives disabled (link-dead)",
        s.state.mode == Mode::kFault && has(FaultCode::kLinkDead));
  check("fault reset after the host is back", s.command(CommandCode::kFaultReset) == Reason::kNone);
  check("robot off after reset", s.wait_for([&s] { return s.state.mode == Mode::kOff; }, 1.0));
  check("startup again acknowledged", s.command(CommandCode::kStartup) == Reason::kNone);
  s.wait_for([&s] { return s.state.mode == Mode::kIdle; }, 3.0);
  check("stop acknowledged", s.command(CommandCode::kStop) == Reason::kNone);
  check("shutdown acknowledged", s.command(CommandCode::kShutdown) == Reason::kNone);
  s.wait_for([&s] { return s.state.mode == Mode::kOff; }, 1.0);

  const auto& c = link.endpoint().counters();
  say("link: rtt %.1f us, %llu frames sent, %llu accepted, %llu refused; %llu STATE frames\n",
      static_cast<double>(link.endpoint().rtt_ns()) / 1e3,
      static_cast<unsigned long long>(c.tx_frames), static_cast<unsigned long long>(c.rx_accepted),
      static_cast<unsigned long long>(c.rx_frames - c.rx_accepted),
      static_cast<unsigned long long>(s.states));
  say("controller loop: period p50 %.1f us, p99 %.1f us, max %.1f us, %u overruns in %llu cycles\n",
      s.state.loop.period_p50_ns / 1e3, s.state.loop.period_p99_ns / 1e3,
      s.state.loop.period_max_ns / 1e3, s.state.loop.overruns,
      static_cast<unsigned long long>(s.state.loop.cycles));
  child.stop(2000);
  std::size_t failed = 0;
  for (const auto& st : steps) failed += st.ok ? 0 : 1;
  say("demo: %zu of %zu checks passed; worst final tip error %.3f mm\n", steps.size() - failed,
      steps.size(), worst);
  if (failed > 0) {
    for (const auto& st : steps) {
      if (!st.ok) std::fprintf(stderr, "sonoservo demo: failed: %s\n", st.what);
    }
  }
  return failed == 0 ? 0 : 1;
}

}  // namespace sonoservo::host
