// Stream deframing: frames split anywhere, garbage between frames, garbage that imitates a
// header, and every counter that says what happened.
#include "sonoservo/protocol/stream.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <random>
#include <vector>

#include "sonoservo/protocol/endpoint.hpp"
#include "test_random.hpp"

namespace sonoservo::protocol {
namespace {

class Stream : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(pair.handshake(0)); }
  std::vector<std::uint8_t> goal(std::uint32_t id) {
    Goal g;
    g.goal_id = id;
    std::array<std::uint8_t, kMaxFrame> out{};
    const auto s = pair.host.send(g, 0, out);
    return {out.begin(), out.begin() + static_cast<std::ptrdiff_t>(s.len)};
  }
  // Feeds `bytes` in chunks of `chunk` and returns the goal ids the controller accepted.
  std::vector<std::uint32_t> run(const std::vector<std::uint8_t>& bytes, std::size_t chunk) {
    std::vector<std::uint32_t> ids;
    std::array<std::uint8_t, kMaxFrame> reply{};
    for (std::size_t off = 0; off < bytes.size();) {
      const std::size_t n = std::min(chunk, bytes.size() - off);
      off += d.feed(std::span(bytes.data() + off, n));
      for (auto f = d.next(); !f.empty(); f = d.next()) {
        const auto r = pair.ctl.receive(f, 0, reply);
        if (r.ok() && std::holds_alternative<Goal>(r.message)) {
          ids.push_back(std::get<Goal>(r.message).goal_id);
        }
        d.consume(authenticated(r.error));
      }
    }
    return ids;
  }
  test::LinkPair pair{test::test_key(), 21};
  StreamDeframer d;
};

TEST_F(Stream, BackToBackFramesAnyChunking) {
  std::vector<std::uint8_t> all;
  for (std::uint32_t i = 1; i <= 5; ++i) {
    const auto f = goal(i);
    all.insert(all.end(), f.begin(), f.end());
  }
  // Each chunk size needs fresh sequence numbers: replay protection would refuse a re-run.
  for (std::size_t chunk : {1U, 7U, 64U, 1000U}) {
    std::vector<std::uint8_t> fresh;
    std::vector<std::uint32_t> expect;
    for (std::uint32_t i = 1; i <= 5; ++i) {
      const auto f = goal(static_cast<std::uint32_t>(chunk * 10 + i));
      expect.push_back(static_cast<std::uint32_t>(chunk * 10 + i));
      fresh.insert(fresh.end(), f.begin(), f.end());
    }
    EXPECT_EQ(run(fresh, chunk), expect) << "chunk " << chunk;
  }
  EXPECT_EQ(d.counters().garbage_bytes, 0U);
  EXPECT_EQ(d.buffered(), 0U);
}

TEST_F(Stream, GarbageBetweenFramesIsSkippedAndCounted) {
  const unsigned seed = 4242;
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> all;
  std::size_t garbage = 0;
  std::vector<std::uint32_t> expect;
  for (std::uint32_t i = 1; i <= 50; ++i) {
    const std::size_t g = rng() % 40;
    for (std::size_t k = 0; k < g; ++k) {
      auto b = static_cast<std::uint8_t>(rng());
      if (b == kMagic[0]) b = 0;  // plain garbage here; look-alike headers are tested below
      all.push_back(b);
    }
    garbage += g;
    const auto f = goal(i);
    all.insert(all.end(), f.begin(), f.end());
    expect.push_back(i);
  }
  EXPECT_EQ(run(all, 13), expect);
  EXPECT_EQ(d.counters().garbage_bytes, garbage);
}

TEST_F(Stream, FakeHeaderWithHugeLengthDoesNotSwallowRealFrames) {
  // "SV", version 1, a length of 200: looks like the start of a frame, is not one.
  std::vector<std::uint8_t> all{kMagic[0], kMagic[1], 1, 0x10, 200, 0, 1, 2, 3, 4, 5, 6, 7, 8};
  std::vector<std::uint32_t> expect;
  for (std::uint32_t i = 1; i <= 4; ++i) {
    const auto f = goal(i);
    all.insert(all.end(), f.begin(), f.end());
    expect.push_back(i);
  }
  EXPECT_EQ(run(all, 5), expect);
  EXPECT_EQ(d.counters().rejected, 1U);
  EXPECT_EQ(d.counters().garbage_bytes, 14U);
}

TEST_F(Stream, CorruptedFrameDroppedNeighboursKept) {
  auto a = goal(1);
  auto b = goal(2);
  auto c = goal(3);
  b[30] ^= 0xFF;
  std::vector<std::uint8_t> all = a;
  all.insert(all.end(), b.begin(), b.end());
  all.insert(all.end(), c.begin(), c.end());
  EXPECT_EQ(run(all, 3), (std::vector<std::uint32_t>{1, 3}));
  EXPECT_EQ(pair.ctl.counters().rx_bad_mac, 1U);
}

TEST_F(Stream, ImpossibleHeadersCounted) {
  std::vector<std::uint8_t> all{kMagic[0], kMagic[1], 99,   0,    kMagic[0],
                                kMagic[1], 1,         0x10, 0xFF, 0xFF};
  const auto f = goal(1);
  all.insert(all.end(), f.begin(), f.end());
  EXPECT_EQ(run(all, 64), (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(d.counters().bad_headers, 2U);
}

}  // namespace
}  // namespace sonoservo::protocol
