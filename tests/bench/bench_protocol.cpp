// bench_protocol: cost of the sonoservo protocol on the hot path.
//   MAC+encode of a GOAL frame, verify+decode of a GOAL frame (through the full endpoint:
//   framing, MAC, replay window, field checks), and a two-process UDP round trip (host sends
//   GOAL, a controller process answers ACK) against a raw UDP echo of the same size, measured
//   in the same run. Prints medians and the round-trip ratio at the end.
// Usage: bench_protocol [--smoke] [Google Benchmark flags]
#include <benchmark/benchmark.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "sonoservo/protocol/endpoint.hpp"
#include "sonoservo/protocol/mac.hpp"
#include "sonoservo/protocol_io/udp.hpp"

namespace {

using namespace sonoservo;
using namespace sonoservo::protocol;
using Buf = std::array<std::uint8_t, kMaxFrame>;

Key bench_key() {
  Key k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(0xA0 + i);
  return k;
}

Goal sample_goal(std::uint32_t id) {
  Goal g;
  g.goal_id = id;
  g.sample_time_ns = 1'000'000 * static_cast<std::int64_t>(id);
  g.has_orientation = true;
  g.orientation_wxyz = {0.5F, 0.5F, 0.5F, 0.5F};
  g.position_mm = {12.F, -3.F, 101.F};
  g.speed_limit_mm_s = 25.F;
  return g;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Two endpoints with an open session, in memory.
struct Pair {
  Endpoint host{Role::kHost, bench_key()};
  Endpoint ctl{Role::kController, bench_key()};
  Pair() {
    Buf a{}, b{}, c{};
    const std::size_t n = host.poll(0, a);
    const auto r = ctl.receive(std::span(a.data(), n), 0, b);
    host.receive(std::span(b.data(), r.reply_len), 0, c);
    const std::size_t hb = host.poll(0, a);
    ctl.receive(std::span(a.data(), hb), 0, c);
  }
};

void BM_GoalMacEncode(benchmark::State& state) {
  Pair p;
  Buf out{};
  std::uint32_t id = 0;
  for (auto _ : state) {
    const auto s = p.host.send(sample_goal(++id), 0, out);
    benchmark::DoNotOptimize(s.len);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 64);
}
BENCHMARK(BM_GoalMacEncode);

void BM_GoalVerifyDecode(benchmark::State& state) {
  Pair p;
  constexpr std::size_t kBatch = 4096;
  std::vector<Buf> frames(kBatch);
  std::vector<std::size_t> lens(kBatch);
  std::uint32_t id = 0;
  auto refill = [&] {
    for (std::size_t i = 0; i < kBatch; ++i)
      lens[i] = p.host.send(sample_goal(++id), 0, frames[i]).len;
  };
  refill();
  std::size_t next = 0;
  Buf reply{};
  std::size_t accepted = 0;
  for (auto _ : state) {
    if (next == kBatch) {
      state.PauseTiming();
      refill();
      next = 0;
      state.ResumeTiming();
    }
    const auto r = p.ctl.receive(std::span(frames[next].data(), lens[next]), 0, reply);
    accepted += r.ok() ? 1 : 0;
    ++next;
    benchmark::DoNotOptimize(r.message);
  }
  if (accepted != static_cast<std::size_t>(state.iterations()))
    state.SkipWithError("frame refused");
}
BENCHMARK(BM_GoalVerifyDecode);

void BM_ForgedGoalRejected(benchmark::State& state) {
  Pair p;
  Buf f{}, reply{};
  const std::size_t n = p.host.send(sample_goal(1), 0, f).len;
  f[20] ^= 1;
  for (auto _ : state) {
    const auto r = p.ctl.receive(std::span(f.data(), n), 0, reply);
    benchmark::DoNotOptimize(r.error);
  }
}
BENCHMARK(BM_ForgedGoalRejected);

// ---- two-process round trips -------------------------------------------------------------

struct Child {
  pid_t pid = -1;
  std::uint16_t port = 0;
};

// Raw echo: sends every datagram straight back.
[[noreturn]] void raw_echo(protocol_io::UdpSocket& s) {
  std::array<std::uint8_t, 2048> buf{};
  protocol_io::Address from;
  std::size_t n = 0;
  while (s.wait_readable(20000)) {
    while (s.receive(buf, n, from) == protocol_io::IoStatus::kOk)
      s.send(std::span(buf.data(), n), from);
  }
  _exit(0);
}

// Controller side: full endpoint; answers HELLO with WELCOME and each GOAL with an ACK.
[[noreturn]] void ack_server(protocol_io::UdpSocket& s) {
  Endpoint ep(Role::kController, bench_key());
  std::array<std::uint8_t, kMaxFrame + 1> in{};
  Buf reply{}, out{};
  protocol_io::Address from;
  std::size_t n = 0;
  while (s.wait_readable(20000)) {
    while (s.receive(in, n, from) == protocol_io::IoStatus::kOk) {
      const auto r = ep.receive(std::span(in.data(), n), now_ns(), reply);
      if (r.reply_len > 0) s.send(std::span(reply.data(), r.reply_len), from);
      if (r.ok() && std::holds_alternative<Goal>(r.message)) {
        Ack a;
        a.request_id = std::get<Goal>(r.message).goal_id;
        a.ref_seq = r.header.seq;
        a.ref_type = MsgType::kGoal;
        const auto sr = ep.send(a, now_ns(), out);
        if (sr.ok()) s.send(std::span(out.data(), sr.len), from);
      }
    }
  }
  _exit(0);
}

Child spawn(bool authenticated) {
  protocol_io::Address a;
  std::string err;
  protocol_io::resolve("127.0.0.1", 0, a, err);
  protocol_io::UdpSocket s;
  if (!s.open(a, err)) {
    std::fprintf(stderr, "bench: %s\n", err.c_str());
    std::exit(1);
  }
  Child c;
  c.port = s.local_port();
  c.pid = fork();
  if (c.pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (authenticated) ack_server(s);
    raw_echo(s);
  }
  return c;
}

struct Client {
  protocol_io::UdpSocket sock;
  protocol_io::Address to;
  Endpoint ep{Role::kHost, bench_key()};
  std::array<std::uint8_t, kMaxFrame + 1> in{};
  Buf out{}, scratch{};
  std::uint32_t id = 0;

  explicit Client(std::uint16_t port) {
    std::string err;
    protocol_io::Address local;
    protocol_io::resolve("127.0.0.1", 0, local, err);
    sock.open(local, err);
    protocol_io::resolve("127.0.0.1", port, to, err);
  }
  bool wait_reply(std::size_t& n) {
    protocol_io::Address from;
    for (int i = 0; i < 1000; ++i) {
      if (sock.receive(in, n, from) == protocol_io::IoStatus::kOk) return true;
      if (!sock.wait_readable(1000)) return false;
    }
    return false;
  }
  bool handshake() {
    for (int attempt = 0; attempt < 50 && !ep.established(); ++attempt) {
      const std::size_t n = ep.poll(now_ns() + attempt * 1'000'000'000LL, out);
      if (n > 0) sock.send(std::span(out.data(), n), to);
      std::size_t r = 0;
      if (wait_reply(r)) ep.receive(std::span(in.data(), r), now_ns(), scratch);
    }
    return ep.established();
  }
  // One authenticated GOAL → ACK round trip, including seal, verify and decode on both ends.
  bool auth_round_trip() {
    const auto s = ep.send(sample_goal(++id), now_ns(), out);
    sock.send(std::span(out.data(), s.len), to);
    std::size_t n = 0;
    while (wait_reply(n)) {
      const auto r = ep.receive(std::span(in.data(), n), now_ns(), scratch);
      if (r.ok() && std::holds_alternative<Ack>(r.message))
        return std::get<Ack>(r.message).request_id == id;
    }
    return false;
  }
  // Same size on the wire both ways, no protocol work.
  bool raw_round_trip() {
    out[0] = static_cast<std::uint8_t>(++id);
    sock.send(std::span(out.data(), 64), to);
    std::size_t n = 0;
    return wait_reply(n) && n == 64 && in[0] == out[0];
  }
};

Child g_raw, g_auth;

void BM_RoundTripRawUdp(benchmark::State& state) {
  Client c(g_raw.port);
  for (auto _ : state) {
    if (!c.raw_round_trip()) {
      state.SkipWithError("raw echo lost");
      break;
    }
  }
}
BENCHMARK(BM_RoundTripRawUdp)->UseRealTime();

void BM_RoundTripGoalAck(benchmark::State& state) {
  Client c(g_auth.port);
  if (!c.handshake()) {
    state.SkipWithError("no session");
    return;
  }
  for (auto _ : state) {
    if (!c.auth_round_trip()) {
      state.SkipWithError("ack lost");
      break;
    }
  }
}
BENCHMARK(BM_RoundTripGoalAck)->UseRealTime();

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Interleaved samples (raw, authenticated, raw, …) so both see the same machine state.
void interleaved_ratio(int samples) {
  Client raw(g_raw.port), auth(g_auth.port);
  if (!auth.handshake()) {
    std::printf("interleaved: no session\n");
    return;
  }
  std::vector<double> tr, ta;
  for (int i = 0; i < samples; ++i) {
    std::int64_t t0 = now_ns();
    if (!raw.raw_round_trip()) continue;
    std::int64_t t1 = now_ns();
    if (!auth.auth_round_trip()) continue;
    std::int64_t t2 = now_ns();
    tr.push_back(static_cast<double>(t1 - t0));
    ta.push_back(static_cast<double>(t2 - t1));
  }
  const double mr = median(tr), ma = median(ta);
  std::printf("\nround trip over loopback UDP, %zu interleaved samples:\n", tr.size());
  std::printf("  raw UDP echo (64 B each way)      median %8.2f us\n", mr / 1e3);
  std::printf("  GOAL -> ACK (sealed, verified)    median %8.2f us\n", ma / 1e3);
  std::printf("  ratio authenticated / raw         %8.3f  (target <= 1.3)\n",
              mr > 0 ? ma / mr : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  if (!crypto_init()) return 1;
  std::vector<char*> args;
  bool smoke = false;
  static char min_time[] = "--benchmark_min_time=0.01";
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--smoke") == 0) {
      smoke = true;
      args.push_back(min_time);
    } else {
      args.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  g_raw = spawn(false);
  g_auth = spawn(true);
  benchmark::RunSpecifiedBenchmarks();
  interleaved_ratio(smoke ? 200 : 20000);
  for (const Child& c : {g_raw, g_auth}) {
    kill(c.pid, SIGTERM);
    waitpid(c.pid, nullptr, 0);
  }
  benchmark::Shutdown();
  return 0;
}
