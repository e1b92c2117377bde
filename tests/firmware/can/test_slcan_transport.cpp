// SlcanTransport over a pty: the test plays the adapter on the master side (answers the open
// sequence, sends frames, noise, BEL, status, hangs up), the transport opens the slave by path.
// Every wait is bounded in count and time.
#include "can/io/slcan_transport.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "can/slcan_codec.hpp"
#include "fake_slcan_adapter.hpp"

namespace sonoservo::can {
namespace {

using namespace std::chrono_literals;
using test::AdapterMode;
using test::FakeAdapter;

/// Receives (bounded: 2 s) until `n` frames came or the transport closed.
std::vector<CanFrame> receive_n(SlcanTransport& t, std::size_t n) {
  std::vector<CanFrame> got;
  std::array<CanFrame, 16> buf{};
  for (int i = 0; i < 400 && got.size() < n && t.state() != BusState::kClosed; ++i) {
    const std::size_t k = t.receive(buf);
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(k));
    if (k == 0) std::this_thread::sleep_for(5ms);
  }
  return got;
}

CanFrame frame(std::uint32_t id, bool extended, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  for (std::uint8_t b : bytes) f.data[f.len++] = b;
  return f;
}

TEST(SlcanTransport, OpenSequenceThenFramesBothWays) {
  FakeAdapter adapter(AdapterMode::kAck);
  SlcanTransport t(adapter.path(), 1'000'000, 921600);
  std::string err;
  ASSERT_TRUE(t.open(err)) << err;
  EXPECT_EQ(t.state(), BusState::kActive);
  EXPECT_EQ(adapter.commands(), (std::vector<std::string>{"C", "S8", "O"}));
  EXPECT_EQ(t.name(), "slcan:" + adapter.path() + "@921600");

  const std::vector<CanFrame> out = {frame(0x601, false, {0x40, 0x41, 0x60, 0, 0, 0, 0, 0}),
                                     frame(0x1234567, true, {}), frame(0x80, false, {1})};
  for (const CanFrame& f : out) EXPECT_TRUE(t.send(f));
  ASSERT_TRUE(adapter.wait_frames(out.size()));
  EXPECT_EQ(adapter.frames(), out);
  EXPECT_EQ(t.counters().tx_frames, 3U);

  adapter.write("t5812AABB\rT1FFFFFFF0\rr7FF3\rt1811111234\r");  // the last one has a timestamp
  const auto in = receive_n(t, 4);
  ASSERT_EQ(in.size(), 4U);
  EXPECT_EQ(in[0], frame(0x581, false, {0xAA, 0xBB}));
  EXPECT_EQ(in[1], frame(0x1FFFFFFF, true, {}));
  EXPECT_TRUE(in[2].rtr);
  EXPECT_EQ(in[2].len, 3);
  EXPECT_EQ(in[3], frame(0x181, false, {0x11}));  // "1234" was the timestamp
  EXPECT_EQ(t.counters().rx_frames, 4U);
  EXPECT_EQ(t.counters().rx_malformed, 0U);
}

TEST(SlcanTransport, ReceiveKeepsWhatDoesNotFit) {
  FakeAdapter adapter(AdapterMode::kAck);
  SlcanTransport t(adapter.path(), 500'000);
  std::string err;
  ASSERT_TRUE(t.open(err)) << err;
  EXPECT_EQ(adapter.commands()[1], "S6");
  std::string burst;
  for (int i = 0; i < 10; ++i) burst += "t10" + std::to_string(i) + "0\r";
  adapter.write(burst);
  std::vector<CanFrame> got;
  std::array<CanFrame, 3> small{};
  for (int i = 0; i < 400 && got.size() < 10; ++i) {
    const std::size_t k = t.receive(small);
    EXPECT_LE(k, small.size());
    got.insert(got.end(), small.begin(), small.begin() + static_cast<std::ptrdiff_t>(k));
    if (k == 0) std::this_thread::sleep_for(5ms);
  }
  ASSERT_EQ(got.size(), 10U);
  for (std::uint32_t i = 0; i < 10; ++i) EXPECT_EQ(got[i].id, 0x100U + i);
}

TEST(SlcanTransport, BelAtOpenIsAClearError) {
  FakeAdapter adapter(AdapterMode::kBelOnBitrate);
  SlcanTransport t(adapter.path(), 250'000);
  std::string err;
  EXPECT_FALSE(t.open(err));
  EXPECT_NE(err.find("slcan:" + adapter.path() + ": adapter refused 'S5' (BEL)"), std::string::npos)
      << err;
  EXPECT_EQ(t.state(), BusState::kClosed);
}

TEST(SlcanTransport, SilentAdapterTimesOut) {
  FakeAdapter adapter(AdapterMode::kSilent);
  SlcanTransport t(adapter.path(), 125'000);
  std::string err;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(t.open(err));
  const auto elapsed = std::chrono::steady_clock::now() - start;
  EXPECT_NE(err.find(adapter.path() + ": no reply to 'C' within 200 ms"), std::string::npos) << err;
  EXPECT_LT(elapsed, 5s);  // generous: the bound is 200 ms
  EXPECT_EQ(adapter.commands(), (std::vector<std::string>{"C"}));
}

TEST(SlcanTransport, OpenErrors) {
  SlcanTransport missing("/nonexistent/ttyACM9", 1'000'000);
  std::string err;
  EXPECT_FALSE(missing.open(err));
  EXPECT_NE(err.find("slcan:/nonexistent/ttyACM9: cannot open /nonexistent/ttyACM9: No such file"),
            std::string::npos)
      << err;
  FakeAdapter adapter(AdapterMode::kAck);
  SlcanTransport odd(adapter.path(), 83'333);
  EXPECT_FALSE(odd.open(err));
  EXPECT_NE(err.find("83333 bit/s is not an SLCAN rate"), std::string::npos) << err;
  SlcanTransport bad_speed(adapter.path(), 1'000'000, 12345);
  EXPECT_FALSE(bad_speed.open(err));
  EXPECT_NE(err.find("line speed 12345 baud is not supported"), std::string::npos) << err;
  EXPECT_FALSE(bad_speed.send(CanFrame{}));
  EXPECT_EQ(bad_speed.counters().tx_dropped, 1U);
}

TEST(SlcanTransport, NoiseAndTruncatedLinesAreDroppedAndCounted) {
  FakeAdapter adapter(AdapterMode::kAck);
  SlcanTransport t(adapter.path(), 1'000'000);
  std::string err;
  ASSERT_TRUE(t.open(err)) << err;
  std::string noise;
  for (int b = 0; b < 256; ++b) noise.push_back(static_cast<char>(b));
  // Every byte value, a truncated frame, bad hex, an overlong line; good frames in between.
  adapter.write(noise + "\rt1001AA\rt12\rt1002G0\r" + std::string(100, '7') + "\rt2000\r");
  const auto in = receive_n(t, 2);
  ASSERT_EQ(in.size(), 2U);
  EXPECT_EQ(in[0], frame(0x100, false, {0xAA}));
  EXPECT_EQ(in[1], frame(0x200, false, {}));
  EXPECT_GE(t.decoder_counters().noise, 1U);
  EXPECT_GE(t.decoder_counters().malformed, 2U);
  EXPECT_EQ(t.decoder_counters().overlong, 2U);  // the 95 printable noise bytes, the 100 '7's
  EXPECT_GE(t.counters().rx_malformed, 4U);
  EXPECT_EQ(t.state(), BusState::kActive);
}

TEST(SlcanTransport, StatusAndRefusals) {
  FakeAdapter adapter(AdapterMode::kAck);
  SlcanTransport t(adapter.path(), 1'000'000);
  std::string err;
  ASSERT_TRUE(t.open(err)) << err;
  EXPECT_TRUE(t.request_status());
  for (int i = 0; i < 400 && adapter.commands().size() < 4; ++i) std::this_thread::sleep_for(5ms);
  ASSERT_EQ(adapter.commands().size(), 4U);
  EXPECT_EQ(adapter.commands()[3], "F");
  adapter.write("F28\r");  // error passive + data overrun (the fake acked "F" with "\r" first)
  adapter.write("\x07");   // a refused frame
  adapter.write("t1230\r");
  const auto in = receive_n(t, 1);
  ASSERT_EQ(in.size(), 1U);
  EXPECT_EQ(t.state(), BusState::kPassive);
  EXPECT_EQ(t.counters().rx_overflow, 1U);
  EXPECT_EQ(t.counters().tx_dropped, 1U);
  adapter.write("F00\rt1230\r");
  ASSERT_EQ(receive_n(t, 1).size(), 1U);
  EXPECT_EQ(t.state(), BusState::kActive);
}

TEST(SlcanTransport, HangupClosesThenRestartReopens) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("sonoservo_slcan_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto link = dir / "ttyCAN";
  std::filesystem::remove(link);
  auto first = std::make_unique<FakeAdapter>(AdapterMode::kAck);
  std::filesystem::create_symlink(first->path(), link);
  SlcanTransport t(link.string(), 1'000'000);
  std::string err;
  ASSERT_TRUE(t.open(err)) << err;
  first->hang_up();  // the adapter is unplugged
  std::array<CanFrame, 4> buf{};
  for (int i = 0; i < 400 && t.state() != BusState::kClosed; ++i) {
    (void)t.receive(buf);
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(t.state(), BusState::kClosed);
  EXPECT_FALSE(t.send(frame(1, false, {})));
  EXPECT_FALSE(t.restart());  // nothing behind the link yet

  FakeAdapter second(AdapterMode::kAck);  // plugged in again (udev moves the link)
  std::filesystem::remove(link);
  std::filesystem::create_symlink(second.path(), link);
  bool back = false;
  for (int i = 0; i < 400 && !back; ++i) {
    back = t.restart();
    if (!back) std::this_thread::sleep_for(5ms);
  }
  ASSERT_TRUE(back);
  EXPECT_EQ(t.state(), BusState::kActive);
  EXPECT_EQ(second.commands(), (std::vector<std::string>{"C", "S8", "O"}));
  EXPECT_TRUE(t.send(frame(0x701, false, {0x05})));
  ASSERT_TRUE(second.wait_frames(1));
  second.write(
      "t7011"
      "05\r");
  EXPECT_EQ(receive_n(t, 1).size(), 1U);
  std::filesystem::remove_all(dir);
}

TEST(SlcanTransport, OutputBufferOverflowIsCounted) {
  FakeAdapter adapter(AdapterMode::kAckThenStopReading);
  SlcanTransport t(adapter.path(), 1'000'000);
  std::string err;
  ASSERT_TRUE(t.open(err)) << err;
  const CanFrame f = frame(0x1FFFFFFF, true, {1, 2, 3, 4, 5, 6, 7, 8});
  int sent = 0;
  for (int i = 0; i < 200'000 && t.send(f); ++i) ++sent;
  EXPECT_GT(sent, 0);
  EXPECT_EQ(t.counters().tx_dropped, 1U);
  EXPECT_GT(t.pending_output(), SlcanTransport::kOutCapacity - slcan::kMaxLine);
  EXPECT_EQ(t.counters().tx_frames, static_cast<std::uint64_t>(sent));
  EXPECT_EQ(t.state(), BusState::kActive);
}

}  // namespace
}  // namespace sonoservo::can
