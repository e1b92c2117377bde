// The latest-value handoff under two threads: the reader never sees a torn value, sees values
// in publication order, and ends with the last one. The payload is a checksummed record.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <random>
#include <thread>

#include "modbus/latest_value.hpp"

namespace sonoservo::fw::modbus {
namespace {

struct Record {
  std::uint64_t seq = 0;
  std::array<std::uint32_t, 30> data{};
  std::uint64_t check = 0;
};

std::uint64_t checksum(const Record& r) {
  std::uint64_t h = r.seq * 0x9E3779B97F4A7C15ULL;
  for (const auto d : r.data) h = (h ^ d) * 0x100000001B3ULL;
  return h;
}

TEST(LatestValue, SingleThreadSemantics) {
  LatestValue<int> v(5);
  int out = 0;
  EXPECT_FALSE(v.fetch(out));
  EXPECT_EQ(out, 5);
  v.publish(1);
  v.publish(2);
  EXPECT_TRUE(v.fetch(out));
  EXPECT_EQ(out, 2);
  EXPECT_FALSE(v.fetch(out));
  EXPECT_EQ(out, 2);
  for (int k = 0; k < 10; ++k) {
    v.publish(100 + k);
    EXPECT_TRUE(v.fetch(out));
    EXPECT_EQ(out, 100 + k);
  }
}

TEST(LatestValue, TwoThreadsNeverTornAlwaysMonotonic) {
  constexpr std::uint64_t kSeed = 20261213;
  constexpr std::uint64_t kCount = 200'000;
  std::printf("LatestValue two-thread test: seed %llu, %llu values\n",
              static_cast<unsigned long long>(kSeed), static_cast<unsigned long long>(kCount));
  LatestValue<Record> v;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    std::mt19937_64 rng(kSeed);
    for (std::uint64_t s = 1; s <= kCount; ++s) {
      Record r;
      r.seq = s;
      for (auto& d : r.data) d = static_cast<std::uint32_t>(rng());
      r.check = checksum(r);
      v.publish(r);
    }
    done.store(true);
  });
  std::uint64_t last = 0;
  std::uint64_t fresh = 0;
  std::uint64_t torn = 0;
  std::uint64_t backwards = 0;
  Record r;
  // Bounded: the writer ends in finite time; once it has, one more fetch must give its last
  // value. The iteration cap only guards against a hang.
  const auto take = [&] {
    if (v.fetch(r)) {
      ++fresh;
      if (r.check != checksum(r)) ++torn;
      if (r.seq <= last) ++backwards;
      last = r.seq;
    }
  };
  for (std::uint64_t it = 0; it < 2'000'000'000ULL; ++it) {
    const bool finished = done.load();
    take();
    if (finished) {
      take();
      break;
    }
  }
  writer.join();
  EXPECT_EQ(torn, 0U);
  EXPECT_EQ(backwards, 0U);
  EXPECT_EQ(last, kCount);
  EXPECT_GT(fresh, 0U);
  std::printf("reader took %llu fresh values\n", static_cast<unsigned long long>(fresh));
}

}  // namespace
}  // namespace sonoservo::fw::modbus
