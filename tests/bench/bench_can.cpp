// CANopen bus figures (the closing-note figures; run alone for numbers):
//  1. Bus load at 1 Mbit/s of the cyclic traffic (RPDOs, SYNC, TPDOs, heartbeats) for 3 joints
//     (boards/sim3.yaml) and 6 joints (boards/puma560.yaml), worst-case bit stuffing, with the
//     SYNC divider and TPDO2 rate that bring it under capacity.
//  2. SLCAN round trip over a pty: the real CanopenBus on the real SlcanTransport against the
//     real `sonoservo sim drives` process; per cycle, SYNC written → last TPDO decoded
//     (median, p99, max), blocking in poll() between reads.
// Usage: bench_can [CYCLES] [--smoke]   (default 3000 cycles per board; --smoke: 200)
#include <poll.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "board/board_loader.hpp"
#include "can/io/slcan_transport.hpp"
#include "canopen/bus_clock.hpp"
#include "canopen/canopen_bus.hpp"
#include "canopen/cob_id.hpp"
#include "canopen/pdo_config.hpp"
#include "cli/spawn.hpp"

namespace {

using namespace sonoservo;

std::int64_t mono_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

class Clock final : public canopen::BusClock {
 public:
  std::int64_t now_ns() override { return mono_ns(); }
  void sleep_ns(std::int64_t ns) override {
    timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    ::nanosleep(&ts, nullptr);
  }
};

/// Forwards to the SLCAN transport; after each SYNC the bench collects the TPDOs itself
/// (timestamping the last one) and hands them to the bus at its next receive().
class Measuring final : public can::CanTransport {
 public:
  explicit Measuring(can::SlcanTransport& inner) : inner_(inner) {}
  bool open(std::string& e) override { return inner_.open(e); }
  void close() override { inner_.close(); }
  bool send(const can::CanFrame& f) override {
    if (f.id == canopen::kSyncId && !f.extended) sync_ns = mono_ns();
    return inner_.send(f);
  }
  std::size_t receive(std::span<can::CanFrame> out) override {
    std::size_t n = 0;
    while (n < out.size() && taken_ < held_.size()) out[n++] = held_[taken_++];
    if (taken_ == held_.size()) held_.clear(), taken_ = 0;
    return n + inner_.receive(out.subspan(n));
  }
  [[nodiscard]] can::BusState state() const override { return inner_.state(); }
  bool restart() override { return inner_.restart(); }
  [[nodiscard]] const can::TransportCounters& counters() const override {
    return inner_.counters();
  }
  [[nodiscard]] const std::string& name() const override { return inner_.name(); }

  /// Reads until `tpdos` TPDOs arrived or `deadline_ns`; the time of the last one, or −1.
  std::int64_t collect(std::size_t tpdos, std::int64_t deadline_ns) {
    std::size_t seen = 0;
    std::int64_t last = -1;
    std::array<can::CanFrame, 32> buf{};
    while (seen < tpdos) {
      const std::int64_t now = mono_ns();
      if (now >= deadline_ns) return -1;
      pollfd p{inner_.fd(), POLLIN, 0};
      ::poll(&p, 1, static_cast<int>(std::max<std::int64_t>(1, (deadline_ns - now) / 1'000'000)));
      const std::size_t n = inner_.receive(buf);
      const std::int64_t t = mono_ns();
      for (std::size_t i = 0; i < n; ++i) {
        held_.push_back(buf[i]);
        const std::uint32_t fc = canopen::function_code(buf[i].id);
        if (fc == canopen::kTpdo1Base || fc == canopen::kTpdo2Base) {
          ++seen;
          last = t;
        }
      }
    }
    return last;
  }

  std::int64_t sync_ns = 0;

 private:
  can::SlcanTransport& inner_;
  std::vector<can::CanFrame> held_;
  std::size_t taken_ = 0;
};

bool load(const std::string& name, fw::Board& b) {
  std::string error;
  if (!fw::load_board(std::string(SONOSERVO_BOARDS_DIR) + "/" + name, b, error)) {
    std::fprintf(stderr, "bench_can: %s\n", error.c_str());
    return false;
  }
  return true;
}

void bus_load_table() {
  std::printf("CAN bus load at 1 Mbit/s, worst-case bit stuffing, per SYNC:\n");
  std::printf("  %-8s %6s %5s %6s %8s %12s %10s\n", "board", "joints", "sync", "tpdo2", "frames",
              "bits/period", "load");
  for (const char* name : {"sim3.yaml", "puma560.yaml"}) {
    fw::Board b;
    if (!load(name, b)) continue;
    b.canopen.bitrate_bps = 1'000'000;
    for (const auto& [sync, tpdo2] :
         std::vector<std::pair<int, int>>{{1, 1}, {1, 4}, {2, 1}, {3, 1}, {4, 1}}) {
      canopen::CanopenOptions o;
      o.sync_divider = static_cast<std::uint8_t>(sync);
      o.tpdo2_every = static_cast<std::uint8_t>(tpdo2);
      const canopen::BusLoad l = canopen::estimate_bus_load(b, o);
      std::printf("  %-8.*s %6zu %5d %6d %8u %6.0f/%-5.0f %9.0f %%\n",
                  static_cast<int>(b.name.size), b.name.chars.data(), b.n_joints, sync, tpdo2,
                  l.frames_per_sync, l.bits_per_sync, l.capacity_bits, 100.0 * l.fraction());
    }
  }
}

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

int slcan_round_trip(const char* board_name, int cycles) {
  fw::Board b;
  if (!load(board_name, b)) return 1;
  char tmpl[] = "/tmp/sonoservo-benchcan-XXXXXX";
  if (::mkdtemp(tmpl) == nullptr) return 1;
  const std::string dir = tmpl;
  host::ChildProcess sim;
  std::string error;
  if (!sim.start({SONOSERVO_HOST_BIN, "sim", "drives", "--board",
                  std::string(SONOSERVO_BOARDS_DIR) + "/" + board_name, "--slcan-link",
                  dir + "/tty", "--ready-file", dir + "/ready", "--quiet"},
                 error)) {
    std::fprintf(stderr, "bench_can: %s\n", error.c_str());
    return 1;
  }
  for (int i = 0; i < 500 && !std::filesystem::exists(dir + "/ready"); ++i) ::usleep(10'000);
  can::SlcanTransport tty(dir + "/tty", 1'000'000);
  Measuring meas(tty);
  Clock clock;
  canopen::CanopenBus bus(b, meas, clock);
  int rc = 0;
  if (!meas.open(error) || !bus.init(error)) {
    std::fprintf(stderr, "bench_can: %s\n", error.c_str());
    rc = 1;
  }
  std::vector<double> rtt_us;
  int late = 0;
  if (rc == 0) {
    std::array<fw::JointFeedback, fw::kMaxJoints> fb{};
    std::array<fw::JointCommand, fw::kMaxJoints> cmd{};
    const std::size_t n = b.n_joints;
    const std::int64_t period = b.period_ns;
    std::int64_t next = mono_ns();
    bus.enable();
    for (int c = 0; c < cycles + 200; ++c) {
      next += period;
      const std::int64_t now = mono_ns();
      bus.begin_cycle(now);
      bus.read(std::span(fb.data(), n));
      for (std::size_t j = 0; j < n; ++j) cmd[j] = {fb[j].position, 0.0, 0.0};
      bus.write(std::span<const fw::JointCommand>(cmd.data(), n));
      bus.end_cycle(now);
      const std::int64_t last = meas.collect(2 * n, next - period / 20);
      if (c >= 200) {  // after enabling and warm-up
        if (last < 0) {
          ++late;
        } else {
          rtt_us.push_back(static_cast<double>(last - meas.sync_ns) / 1e3);
        }
      }
      timespec ts{static_cast<time_t>(next / 1'000'000'000),
                  static_cast<long>(next % 1'000'000'000)};
      ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    }
    std::printf(
        "SLCAN round trip over a pty, %s (%zu drives, %zu TPDOs per SYNC), %d cycles: SYNC → last "
        "TPDO median %.0f us, p99 %.0f us, max %.0f us; %d cycles without every TPDO within the "
        "period; drives %s\n",
        board_name, n, 2 * n, cycles, pct(rtt_us, 0.5), pct(rtt_us, 0.99), pct(rtt_us, 1.0), late,
        bus.enabled() ? "enabled" : "NOT enabled");
    if (!bus.enabled() || rtt_us.size() < static_cast<std::size_t>(cycles) / 2) rc = 1;
  }
  bus.disable();
  sim.stop(2000);
  std::filesystem::remove_all(dir);
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  int cycles = 3000;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--smoke") == 0) {
      cycles = 200;
    } else {
      cycles = std::max(100, std::atoi(argv[i]));
    }
  }
  bus_load_table();
  int rc = 0;
  for (const char* board : {"sim3.yaml", "puma560.yaml"}) rc |= slcan_round_trip(board, cycles);
  return rc;
}
