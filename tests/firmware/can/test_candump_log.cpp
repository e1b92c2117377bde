// CandumpLogTransport over an in-memory transport: the log holds exactly the frames that
// passed, in order, in candump -l format; log2asc (can-utils) reads it where installed.
#include "can/io/candump_log_transport.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "can/candump_format.hpp"
#include "can/io/make_transport.hpp"

namespace sonoservo::can {
namespace {

/// A transport in memory: what is sent is recorded, what is queued is received.
class MemoryTransport final : public CanTransport {
 public:
  bool open(std::string& error) override {
    if (fail_open) {
      error = "memory: refused";
      return false;
    }
    state_ = BusState::kActive;
    return true;
  }
  void close() override { state_ = BusState::kClosed; }
  bool send(const CanFrame& f) override {
    if (state_ == BusState::kClosed) return false;
    sent.push_back(f);
    ++counters_.tx_frames;
    return true;
  }
  std::size_t receive(std::span<CanFrame> out) override {
    std::size_t n = 0;
    while (n < out.size() && !incoming.empty()) {
      out[n++] = incoming.front();
      incoming.pop_front();
    }
    return n;
  }
  [[nodiscard]] BusState state() const override { return state_; }
  bool restart() override { return true; }
  [[nodiscard]] const TransportCounters& counters() const override { return counters_; }
  [[nodiscard]] const std::string& name() const override { return name_; }

  bool fail_open = false;
  std::vector<CanFrame> sent;
  std::deque<CanFrame> incoming;

 private:
  BusState state_ = BusState::kClosed;
  TransportCounters counters_;
  std::string name_ = "memory:0";
};

std::filesystem::path temp_log(const char* tag) {
  return std::filesystem::temp_directory_path() /
         ("sonoservo_" + std::string(tag) + "_" + std::to_string(::getpid()) + ".log");
}

std::vector<std::string> read_lines(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(CandumpLogTransport, LogHoldsExactlyTheFramesThatPassed) {
  const auto path = temp_log("candump");
  auto memory = std::make_unique<MemoryTransport>();
  MemoryTransport* mem = memory.get();
  CandumpLogTransport log(std::move(memory), path.string(), "can0");
  std::string err;
  ASSERT_TRUE(log.open(err)) << err;
  EXPECT_EQ(log.name(), "memory:0");

  std::vector<CanFrame> expected;
  for (std::uint32_t i = 0; i < 50; ++i) {
    CanFrame tx;
    tx.id = 0x600 + (i % 16);
    tx.len = static_cast<std::uint8_t>(i % 9);
    for (std::uint8_t b = 0; b < tx.len; ++b) tx.data[b] = static_cast<std::uint8_t>(i + b);
    ASSERT_TRUE(log.send(tx));
    expected.push_back(tx);
    CanFrame rx;
    rx.id = 0x1000000 + i;
    rx.extended = true;
    rx.rtr = (i % 5) == 0;
    rx.len = 2;
    if (!rx.rtr) rx.data = {0xAB, static_cast<std::uint8_t>(i), 0, 0, 0, 0, 0, 0};
    mem->incoming.push_back(rx);
    std::array<CanFrame, 4> buf{};
    ASSERT_EQ(log.receive(buf), 1U);
    expected.push_back(rx);
  }
  CanFrame error;
  error.error = true;
  error.id = 0x040;
  error.len = 8;
  mem->incoming.push_back(error);
  std::array<CanFrame, 4> buf{};
  ASSERT_EQ(log.receive(buf), 1U);
  expected.push_back(error);
  log.close();
  mem = nullptr;
  EXPECT_EQ(log.log_written(), expected.size());
  EXPECT_EQ(log.log_dropped(), 0U);

  const auto lines = read_lines(path);
  ASSERT_EQ(lines.size(), expected.size());
  std::int64_t last_ns = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    candump::Record rec;
    ASSERT_EQ(candump::parse(lines[i], rec), candump::ParseError::kNone) << lines[i];
    EXPECT_EQ(rec.frame, expected[i]) << lines[i];
    EXPECT_STREQ(rec.interface.data(), "can0");
    EXPECT_GE(rec.time_ns, last_ns);
    EXPECT_GT(rec.time_ns, 1'600'000'000LL * 1'000'000'000LL);  // a realtime clock stamp
    last_ns = rec.time_ns;
  }

  if (!std::filesystem::exists("/usr/bin/log2asc")) {
    std::filesystem::remove(path);
    GTEST_SKIP() << "/usr/bin/log2asc not installed (apt install can-utils): format check skipped";
  }
  const auto asc = temp_log("candump_asc");
  const std::string cmd =
      "/usr/bin/log2asc -I " + path.string() + " -O " + asc.string() + " can0 2>/dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  const auto asc_lines = read_lines(asc);
  std::size_t rx_lines = 0;
  std::size_t error_lines = 0;
  for (const std::string& l : asc_lines) {
    if (l.find(" Rx ") != std::string::npos) ++rx_lines;
    if (l.find("ErrorFrame") != std::string::npos) ++error_lines;
  }
  EXPECT_EQ(rx_lines, expected.size() - 1);  // log2asc calls every frame Rx
  EXPECT_EQ(error_lines, 1U);
  std::filesystem::remove(path);
  std::filesystem::remove(asc);
}

TEST(CandumpLogTransport, OpenErrors) {
  CandumpLogTransport bad_path(std::make_unique<MemoryTransport>(), "/nonexistent/dir/x.log");
  std::string err;
  EXPECT_FALSE(bad_path.open(err));
  EXPECT_EQ(err.rfind("candump log /nonexistent/dir/x.log: cannot open: No such file", 0), 0U)
      << err;

  auto refusing = std::make_unique<MemoryTransport>();
  refusing->fail_open = true;
  const auto path = temp_log("candump_refused");
  CandumpLogTransport log(std::move(refusing), path.string());
  EXPECT_FALSE(log.open(err));
  EXPECT_EQ(err, "memory: refused");
  log.close();
  std::filesystem::remove(path);
}

TEST(CandumpLogTransport, FramesRefusedByTheInnerTransportAreNotLogged) {
  const auto path = temp_log("candump_refused_tx");
  CandumpLogTransport log(std::make_unique<MemoryTransport>(), path.string());
  std::string err;
  ASSERT_TRUE(log.open(err)) << err;
  log.inner().close();  // the device went away
  EXPECT_FALSE(log.send(CanFrame{}));
  log.close();
  EXPECT_EQ(log.log_written(), 0U);
  EXPECT_TRUE(read_lines(path).empty());
  std::filesystem::remove(path);
}

TEST(CanMakeTransport, BuildsEachKind) {
  std::string err;
  auto slcan = make_transport("slcan:/dev/ttyACM0@921600", 1'000'000, err);
  ASSERT_NE(slcan, nullptr) << err;
  EXPECT_EQ(slcan->name(), "slcan:/dev/ttyACM0@921600");
  EXPECT_EQ(slcan->state(), BusState::kClosed);
  auto socketcan = make_transport("socketcan:can1", 500'000, err);
  ASSERT_NE(socketcan, nullptr) << err;
  EXPECT_EQ(socketcan->name(), "socketcan:can1");
  auto gs = make_transport("gs_usb:1209:2323", 250'000, err);
  ASSERT_NE(gs, nullptr) << err;
  EXPECT_EQ(gs->name(), "gs_usb:1209:2323");

  const auto path = temp_log("make_transport");
  auto logged = with_candump_log(std::move(socketcan), path.string(), err);
  ASSERT_NE(logged, nullptr) << err;
  EXPECT_EQ(logged->name(), "socketcan:can1");
  std::filesystem::remove(path);
}

TEST(CanMakeTransport, Errors) {
  std::string err;
  EXPECT_EQ(make_transport("foo:bar", 1'000'000, err), nullptr);
  EXPECT_EQ(err, "transport spec 'foo:bar': unknown kind 'foo' (slcan, socketcan, gs_usb)");
  EXPECT_EQ(make_transport("slcan:/dev/ttyACM0", 83'333, err), nullptr);
  EXPECT_EQ(err,
            "slcan:/dev/ttyACM0: 83333 bit/s is not an SLCAN rate (10k, 20k, 50k, 100k, "
            "125k, 250k, 500k, 800k, 1M)");
  EXPECT_EQ(make_transport("socketcan:can0", 0, err), nullptr);
  EXPECT_NE(err.find("bit rate must be positive"), std::string::npos);
  EXPECT_EQ(with_candump_log(make_transport("socketcan:can0", 1'000'000, err),
                             "/nonexistent/dir/can.log", err),
            nullptr);
  EXPECT_EQ(err.rfind("candump log /nonexistent/dir/can.log: cannot open: No such file", 0), 0U)
      << err;
  EXPECT_EQ(with_candump_log(nullptr, "/tmp/x.log", err), nullptr);
  EXPECT_NE(err.find("no transport to log"), std::string::npos);
  EXPECT_EQ(with_candump_log(make_transport("socketcan:can0", 1'000'000, err), "/tmp/x.log", err,
                             "averyveryverylongname"),
            nullptr);
  EXPECT_NE(err.find("longer than 15 characters"), std::string::npos);
}

}  // namespace
}  // namespace sonoservo::can
