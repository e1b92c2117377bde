// The running control cycle allocates nothing and takes no page faults after warm-up: malloc,
// free, calloc, realloc and every operator new/delete are interposed and counted, on the loop's
// thread, while 10 000 cycles run with goal and heartbeat traffic from a host over real loopback
// UDP, a force sensor streaming RDT records over UDP, and the telemetry writer thread taking a
// sample of every cycle and the events, and the simulated plant's truth published to a
// shared-memory file every cycle (--sim-truth). (The writer thread itself may allocate: it formats
// text; it is not counted.) Not built with sanitizers: they interpose the allocator themselves.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "alloc_counter.hpp"
#include "board/board_loader.hpp"
#include "ctl_loop.hpp"
#include "inputs/rdt_codec.hpp"
#include "rt/rt_setup.hpp"
#include "test_random.hpp"

namespace sonoservo::fw {
namespace {

using namespace protocol;
constexpr std::int64_t kMs = 1'000'000;

struct Host {
  Endpoint ep;
  protocol_io::UdpSocket sock;
  protocol_io::Address ctl;
  std::array<std::uint8_t, kMaxFrame + 1> in{};
  std::array<std::uint8_t, kMaxFrame> out{};
  std::array<std::uint8_t, kMaxFrame> scratch{};
  std::uint64_t states = 0;

  Host(test::DeterministicBytes& rng, std::uint16_t port)
      : ep(Role::kHost, test::test_key(), {}, rng.source()) {
    std::string err;
    protocol_io::Address local;
    protocol_io::resolve("127.0.0.1", 0, local, err);
    sock.open(local, err);
    protocol_io::resolve("127.0.0.1", port, ctl, err);
  }
  void pump(std::int64_t t) {
    const std::size_t n = ep.poll(t, out);
    if (n > 0) sock.send(std::span(out.data(), n), ctl);
    std::size_t got = 0;
    protocol_io::Address from;
    while (sock.receive(in, got, from) == protocol_io::IoStatus::kOk) {
      const auto r = ep.receive(std::span(in.data(), got), t, scratch);
      if (r.ok() && std::holds_alternative<State>(r.message)) ++states;
    }
  }
  void send(const Message& m, std::int64_t t) {
    const auto s = ep.send(m, t, out);
    if (s.ok()) sock.send(std::span(out.data(), s.len), ctl);
  }
};

// A Net F/T sensor played by the test: answers the source's start request with one record per
// call of pump().
struct Sensor {
  protocol_io::UdpSocket sock;
  protocol_io::Address client;
  std::uint32_t seq = 0;
  std::array<std::uint8_t, 64> buf{};
  Sensor() {
    std::string err;
    protocol_io::Address local;
    protocol_io::resolve("127.0.0.1", 0, local, err);
    sock.open(local, err);
  }
  void pump() {
    std::size_t n = 0;
    protocol_io::Address from;
    while (sock.receive(buf, n, from) == protocol_io::IoStatus::kOk) client = from;
    if (!client.valid()) return;
    inputs::rdt::Record r;
    r.rdt_sequence = ++seq;
    r.ft_sequence = seq;
    r.counts = {0, 0, 200'000, 0, 0, 0};  // 0.2 N
    const std::size_t len = inputs::rdt::encode_record(r, buf);
    sock.send(std::span(buf.data(), len), client);
  }
};

TEST(RtAlloc, NoAllocationOrPageFaultIn10000CyclesWithTraffic) {
  test::DeterministicBytes ctl_rng(5), host_rng(6);
  Board board;
  std::string err;
  ASSERT_TRUE(load_board(SONOSERVO_BOARDS_DIR "/sim3.yaml", board, err)) << err;
  CtlLoopConfig cfg;
  CtlLoop loop(test::test_key(), board, cfg, ctl_rng.source());
  ASSERT_TRUE(loop.ok()) << loop.error();
  protocol_io::Address listen;
  ASSERT_TRUE(protocol_io::resolve("127.0.0.1", 0, listen, err));
  ASSERT_TRUE(loop.open(listen, err)) << err;
  Host host(host_rng, loop.link().local_port());
  Sensor sensor;
  ASSERT_TRUE(loop.inputs().add(
      "netft:127.0.0.1:" + std::to_string(sensor.sock.local_port()) + ",timeout_ms=500", 0, err))
      << err;
  const auto dir =
      std::filesystem::temp_directory_path() / ("sonoservo_rt_alloc_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  telemetry::TelemetryWriterConfig tcfg;
  tcfg.telemetry_path = (dir / "telemetry.csv").string();
  tcfg.log_path = (dir / "events.log").string();
  tcfg.layout.n_joints = board.n_joints;
  telemetry::TelemetryWriter writer(tcfg);
  ASSERT_TRUE(writer.open(err) && writer.start(err)) << err;
  loop.attach_telemetry(writer, 1000.0);  // every cycle
  // --sim-truth: the plant's true state published every cycle (on a tmpfs where there is one).
  const std::string truth_path =
      (std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm") : dir) /
      ("sonoservo_rt_alloc_truth_" + std::to_string(::getpid()));
  ASSERT_TRUE(loop.open_sim_truth(truth_path, err)) << err;
  protocol_io::SimTruthReader truth;
  ASSERT_TRUE(truth.open(truth_path, err)) << err;

  // Warm-up (not counted): open the session, start up, follow.
  std::int64_t t = 1'000 * kMs;
  auto run = [&](int cycles, std::uint32_t& goal_id) {
    for (int i = 0; i < cycles; ++i) {
      t += kMs;
      if (i % 40 == 0 && host.ep.established()) {
        Goal g;
        g.goal_id = ++goal_id;
        g.sample_time_ns = t;
        g.position_mm = {static_cast<float>(10 + (goal_id % 20)), -5.F, 110.F};
        host.send(g, t);
      }
      host.pump(t);
      sensor.pump();
      loop.cycle(t, false, 1000);
    }
  };
  std::uint32_t goal_id = 0;
  run(50, goal_id);
  ASSERT_TRUE(host.ep.established());
  Command c;
  c.request_id = 1;
  c.code = CommandCode::kStartup;
  host.send(c, t);
  run(100, goal_id);  // the simulated drives take 20 cycles to enable
  ASSERT_EQ(loop.controller().mode(), Mode::kIdle);
  c.request_id = 2;
  c.code = CommandCode::kFollow;
  host.send(c, t);
  run(1000, goal_id);
  ASSERT_EQ(loop.controller().mode(), Mode::kFollowing);
  const std::uint64_t accepted_before = loop.link().endpoint().counters().rx_accepted;
  const std::uint64_t states_before = host.states;

  const std::uint64_t published_before = loop.sim_truth().published();
  const long faults_before = minor_faults_now();
  test::alloc_count_start();
  run(10'000, goal_id);
  const long calls = test::alloc_count_stop();
  const long faults_after = minor_faults_now();

  EXPECT_EQ(calls, 0) << "allocator calls during 10000 cycles";
  EXPECT_EQ(faults_after - faults_before, 0) << "minor page faults during 10000 cycles";
  // The cycles really did the work: goals and heartbeats in, STATE out.
  EXPECT_GE(loop.link().endpoint().counters().rx_accepted - accepted_before, 250U + 190U);
  EXPECT_GE(host.states - states_before, 450U);
  EXPECT_EQ(loop.controller().mode(), Mode::kFollowing);
  EXPECT_EQ(loop.link().endpoint().counters().rx_bad_mac, 0U);
  // The force source was fed and valid, and the writer got a sample of every cycle.
  EXPECT_TRUE(loop.inputs().sample().force_valid);
  EXPECT_NEAR(loop.inputs().sample().force_n, 0.2, 1e-9);
  EXPECT_EQ(loop.controller().faults(), 0U);
  // The truth was published every cycle and is the plant's (the loop ran on the simulated bus).
  EXPECT_EQ(loop.sim_truth().published() - published_before, 10'000U);
  protocol_io::SimTruthSample ts_truth;
  ASSERT_TRUE(truth.read(ts_truth));
  EXPECT_EQ(ts_truth.cycle, loop.stats().snapshot().cycles);
  EXPECT_EQ(ts_truth.time_ns, t + board.period_ns);
  ASSERT_EQ(ts_truth.n_joints, board.n_joints);
  for (std::size_t j = 0; j < board.n_joints; ++j)
    EXPECT_EQ(ts_truth.position[j], loop.sim_bus()->plant().true_position(j)) << j;
  const telemetry::TelemetryStats ts = writer.stop();
  EXPECT_GE(ts.samples_written + ts.samples_dropped, 11'150U);
  EXPECT_GE(ts.events_written, 2U);  // the accepted commands
  std::filesystem::remove_all(dir);
}

TEST(RtAlloc, CounterSeesAllocations) {
  // The interposition works: an allocation while armed is counted.
  test::alloc_count_start();
  // volatile: the pointers escape, so the compiler cannot drop the malloc/free pair.
  void* volatile p = std::malloc(64);
  int* volatile q = new int(3);
  const long calls = test::alloc_count_stop();
  std::free(p);
  delete q;
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace sonoservo::fw
