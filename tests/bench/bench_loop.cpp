// bench_loop: wake-up latency of sonoservo-ctl's real loop (absolute-deadline clock_nanosleep,
// running the real control cycle on the sim3 board) against cyclictest (Debian rt-tests) at the
// same period and priority, measured in the same run, one after the other.
// Latency = time of waking − the deadline asked for. Prints p50, p99, p99.9 and max of each and
// their ratios. Usage: bench_loop [cycles] [priority] [period_us]
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "board/board_loader.hpp"
#include "ctl_loop.hpp"
#include "rt/loop_clock.hpp"
#include "rt/rt_setup.hpp"

extern char** environ;

namespace {

using namespace sonoservo;
using namespace sonoservo::fw;

struct Percentiles {
  double p50 = 0, p99 = 0, p999 = 0, max = 0;  // [us]
};

Percentiles from_sorted(const std::vector<double>& v) {
  auto at = [&v](double p) {
    return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
  };
  return {at(0.5), at(0.99), at(0.999), v.back()};
}

Percentiles our_loop(int cycles, std::int64_t period_ns) {
  Board board;
  std::string err;
  if (!load_board(SONOSERVO_BOARDS_DIR "/sim3.yaml", board, err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    std::exit(1);
  }
  board.period_ns = period_ns;
  protocol::Key key{};
  CtlLoop loop(key, board, CtlLoopConfig{});
  protocol_io::Address a;
  protocol_io::resolve("127.0.0.1", 0, a, err);
  if (!loop.ok() || !loop.open(a, err)) std::exit(1);
  std::vector<double> lat;
  lat.reserve(static_cast<std::size_t>(cycles));
  LoopClock clock(period_ns);
  clock.start();
  for (int i = 0; i < cycles; ++i) {
    const std::int64_t deadline = clock.deadline_ns();
    bool overrun = false;
    const std::int64_t woke = clock.wait(overrun);
    lat.push_back(static_cast<double>(woke - deadline) / 1e3);
    loop.cycle(woke, overrun);
  }
  std::sort(lat.begin(), lat.end());
  return from_sorted(lat);
}

// Runs cyclictest with a histogram and turns it into percentiles.
bool cyclictest(int cycles, int priority, int period_us, Percentiles& out) {
  int fds[2];
  if (pipe(fds) != 0) return false;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  const std::string p = "-p" + std::to_string(priority), i = "-i" + std::to_string(period_us),
                    l = "-l" + std::to_string(cycles);
  std::vector<std::string> args{"cyclictest", "-m", "-q", "-h10000", "-t1", p, i, l};
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, "cyclictest", &fa, nullptr, argv.data(), environ) != 0) return false;
  close(fds[1]);
  std::string text;
  std::array<char, 4096> buf{};
  ssize_t n = 0;
  while ((n = read(fds[0], buf.data(), buf.size())) > 0)
    text.append(buf.data(), static_cast<std::size_t>(n));
  close(fds[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  std::istringstream in(text);
  std::string line;
  std::vector<std::pair<double, long>> hist;
  double max_us = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (line.rfind("# Max Latencies:", 0) == 0) max_us = std::atof(line.substr(16).c_str());
      continue;
    }
    long us = 0, count = 0;
    if (std::sscanf(line.c_str(), "%ld %ld", &us, &count) == 2 && count > 0) {
      hist.emplace_back(static_cast<double>(us), count);
    }
  }
  long total = 0;
  for (auto& h : hist) total += h.second;
  if (total == 0) return false;
  auto pct = [&](double q) {
    long seen = 0;
    for (auto& h : hist) {
      seen += h.second;
      if (static_cast<double>(seen) >= q * static_cast<double>(total)) return h.first;
    }
    return hist.back().first;
  };
  out = {pct(0.5), pct(0.99), pct(0.999), max_us};
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const int cycles = argc > 1 ? std::atoi(argv[1]) : 20000;
  const int priority = argc > 2 ? std::atoi(argv[2]) : 80;
  const int period_us = argc > 3 ? std::atoi(argv[3]) : 1000;
  RtRequest req;
  req.priority = priority;
  const RtReport rep = apply_rt(req);
  for (const auto& w : rep.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("%d cycles at %d us, SCHED_FIFO %d %s, memory %s\n", cycles, period_us, priority,
              rep.scheduler_set ? "set" : "NOT set", rep.memory_locked ? "locked" : "not locked");
  const Percentiles ours = our_loop(cycles, std::int64_t{period_us} * 1000);
  Percentiles ct;
  const bool have_ct = cyclictest(cycles, priority, period_us, ct);
  std::printf("wake-up latency [us]      p50      p99    p99.9      max\n");
  std::printf("sonoservo-ctl loop   %8.1f %8.1f %8.1f %8.1f\n", ours.p50, ours.p99, ours.p999,
              ours.max);
  if (!have_ct) {
    std::printf("cyclictest: not available (apt-get install rt-tests)\n");
    return 0;
  }
  std::printf("cyclictest           %8.1f %8.1f %8.1f %8.1f\n", ct.p50, ct.p99, ct.p999, ct.max);
  auto r = [](double a, double b) { return b > 0 ? a / b : 0.0; };
  std::printf("ratio (target <= 1.25) %6.2f %8.2f %8.2f %8.2f\n", r(ours.p50, ct.p50),
              r(ours.p99, ct.p99), r(ours.p999, ct.p999), r(ours.max, ct.max));
  return 0;
}
