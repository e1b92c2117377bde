// The adapter side of SLCAN: command replies like a CANable, refusal while closed, frames both
// ways, corruption and truncation with a fixed seed (printed), the output delay.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "can/slcan_codec.hpp"
#include "sim_drives/slcan_adapter.hpp"

namespace sonoservo::host::sim_drives {
namespace {

struct AdapterRig {
  explicit AdapterRig(std::uint64_t seed = 1) : adapter(seed) {}
  SlcanAdapter adapter;
  FrameList to_bus;
  std::int64_t now = 0;

  std::string say(const std::string& text) {
    to_bus.clear();
    adapter.on_host_bytes(
        std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()), now, to_bus);
    return drain();
  }
  std::string drain() {
    std::array<std::uint8_t, 4096> buf{};
    const std::size_t n = adapter.take_due(now, buf);
    return std::string(reinterpret_cast<const char*>(buf.data()), n);
  }
};

can::CanFrame heartbeat(std::uint8_t node, std::uint8_t state) {
  can::CanFrame f;
  f.id = 0x700U + node;
  f.len = 1;
  f.data[0] = state;
  return f;
}

TEST(SlcanAdapter, CommandRepliesLikeACanable) {
  AdapterRig r;
  EXPECT_EQ(r.say("C\r"), "\r");  // closing a closed channel is fine
  EXPECT_EQ(r.say("S8\r"), "\r");
  EXPECT_EQ(r.adapter.bitrate_bps(), 1'000'000U);
  EXPECT_EQ(r.say("S9\r"), "\a");
  EXPECT_EQ(r.say("s011C\r"), "\a");
  EXPECT_EQ(r.say("V\r"), "V1013\r");
  EXPECT_EQ(r.say("N\r"), "NSS01\r");
  EXPECT_EQ(r.say("F\r"), "F00\r");
  EXPECT_EQ(r.say("Z0\r"), "\r");
  EXPECT_EQ(r.say("Q\r"), "\a");
  EXPECT_EQ(r.say("O\r"), "\r");
  EXPECT_TRUE(r.adapter.is_open());
  EXPECT_EQ(r.say("O\r"), "\a");   // already open
  EXPECT_EQ(r.say("S6\r"), "\a");  // bit rate only while closed
  EXPECT_EQ(r.say("C\rS8\rO\r"), "\r\r\r");
  EXPECT_EQ(r.say("\r\r"), "");  // empty lines flush, no reply
}

TEST(SlcanAdapter, FramesOnlyWhileOpen) {
  AdapterRig r;
  EXPECT_EQ(r.say("t0800\r"), "\a");
  EXPECT_EQ(r.to_bus.size(), 0U);
  r.adapter.on_bus_frame(heartbeat(1, 0x7F), r.now);
  EXPECT_EQ(r.drain(), "");
  EXPECT_EQ(r.adapter.counters().frames_not_open, 1U);
  r.say("S8\rO\r");
  EXPECT_EQ(r.say("t00028201\r"), "z\r");
  ASSERT_EQ(r.to_bus.size(), 1U);
  EXPECT_EQ(r.to_bus.frames()[0].id, 0U);
  EXPECT_EQ(r.to_bus.frames()[0].len, 2);
  EXPECT_EQ(r.to_bus.frames()[0].data[0], 0x82);
  r.adapter.on_bus_frame(heartbeat(2, 0x05), r.now);
  EXPECT_EQ(r.drain(), "t702105\r");
  // Listen-only refuses frames from the host.
  r.say("C\rL\r");
  EXPECT_EQ(r.say("t0800\r"), "\a");
  // Timestamps on: four hex digits of ms after the data.
  r.say("C\rZ1\rO\r");
  r.now = 1'234'000'000;
  r.adapter.on_bus_frame(heartbeat(2, 0x05), r.now);
  EXPECT_EQ(r.drain(), "t70210504D2\r");
}

TEST(SlcanAdapter, CorruptionAndTruncationWithAFixedSeed) {
  constexpr std::uint64_t kSeed = 20261213;
  std::printf("corruption seed: %llu\n", static_cast<unsigned long long>(kSeed));
  AdapterRig r(kSeed);
  r.say("S8\rO\r");
  can::CanFrame f;
  f.id = 0x181;
  f.len = 7;
  for (std::uint8_t i = 0; i < 7; ++i) f.data[i] = static_cast<std::uint8_t>(0x10 + i);
  std::array<char, can::slcan::kMaxLine> enc{};
  const std::size_t n = can::slcan::encode_frame(f, enc);
  const std::string clean(enc.data(), n);

  SlcanFaults faults;
  faults.truncate_probability = 1.0;
  r.adapter.set_faults(faults);
  can::slcan::Decoder dec;
  can::slcan::Line line;
  for (int i = 0; i < 100; ++i) {
    r.adapter.on_bus_frame(f, r.now);
    const std::string out = r.drain();
    ASSERT_LT(out.size(), clean.size());
    ASSERT_EQ(out.back(), '\r');
    for (const char c : out) EXPECT_FALSE(dec.push(static_cast<std::uint8_t>(c), line));
  }
  EXPECT_EQ(dec.counters().malformed, 100U);
  EXPECT_EQ(r.adapter.counters().truncated, 100U);

  faults = SlcanFaults{};
  faults.corrupt_probability = 1.0;
  r.adapter.set_faults(faults);
  int differs = 0;
  int still_frames = 0;
  for (int i = 0; i < 200; ++i) {
    r.adapter.on_bus_frame(f, r.now);
    const std::string out = r.drain();
    differs += out != clean ? 1 : 0;
    for (const char c : out) {
      if (dec.push(static_cast<std::uint8_t>(c), line) && line.kind == can::slcan::LineKind::kFrame)
        ++still_frames;  // a flipped data digit still decodes: SLCAN has no checksum
    }
  }
  EXPECT_EQ(differs, 200);
  EXPECT_EQ(r.adapter.counters().corrupted, 200U);
  EXPECT_GT(still_frames, 0);
  EXPECT_LT(still_frames, 200);

  // The same seed gives the same bytes.
  AdapterRig a(kSeed);
  AdapterRig b(kSeed);
  for (AdapterRig* x : {&a, &b}) {
    x->say("S8\rO\r");
    x->adapter.set_faults(faults);
  }
  for (int i = 0; i < 50; ++i) {
    a.adapter.on_bus_frame(f, 0);
    b.adapter.on_bus_frame(f, 0);
    EXPECT_EQ(a.drain(), b.drain());
  }
}

TEST(SlcanAdapter, DelayHoldsOutputBack) {
  AdapterRig r;
  SlcanFaults faults;
  faults.delay_ns = 5'000'000;
  r.adapter.set_faults(faults);
  EXPECT_EQ(r.say("S8\r"), "");
  std::int64_t due = 0;
  ASSERT_TRUE(r.adapter.next_due(due));
  EXPECT_EQ(due, 5'000'000);
  r.now = 4'999'999;
  EXPECT_EQ(r.drain(), "");
  r.now = 5'000'000;
  EXPECT_EQ(r.drain(), "\r");
  EXPECT_FALSE(r.adapter.next_due(due));
}

}  // namespace
}  // namespace sonoservo::host::sim_drives
