// Candidate voxels (detect/candidates.hpp): the brightest voxels, the budget, the floor.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "detect/candidates.hpp"

namespace sonoservo::detect {
namespace {

TEST(Candidates, KeepsTheBrightestWithinBudget) {
  const std::uint64_t seed = 4242;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  std::vector<std::uint8_t> v(64 * 1000 + 17);
  std::mt19937_64 rng(seed);  // the raw engine's sequence is fixed by the standard
  for (auto& x : v) x = static_cast<std::uint8_t>(rng() % 121U);
  // 300 bright voxels spread over the volume, values 200..255.
  std::vector<std::uint32_t> bright;
  for (int k = 0; k < 300; ++k) {
    const auto i = static_cast<std::uint32_t>(rng() % v.size());
    v[i] = static_cast<std::uint8_t>(200 + k % 56);
  }
  CandidateScratch scratch;
  Candidates c;
  find_candidates(v, 400, 60, scratch, c);
  EXPECT_LE(c.size(), 800U);
  EXPECT_GE(c.size(), 250U);
  // Every voxel at or above the chosen level is in the set, none below it.
  std::size_t above = 0;
  for (auto x : v) above += x >= c.threshold ? 1U : 0U;
  EXPECT_EQ(above, c.size());
  for (std::size_t k = 0; k < c.size(); ++k) {
    EXPECT_EQ(v[c.index[k]], c.value[k]);
    EXPECT_GE(c.value[k], c.threshold);
  }
  EXPECT_GT(c.threshold, 120);  // the speckle is left out
}

TEST(Candidates, FloorAndTail) {
  std::vector<std::uint8_t> v(64 * 10 + 5, 10);
  v.back() = 90;  // in the short tail run
  v[3] = 50;      // below the floor
  CandidateScratch scratch;
  Candidates c;
  find_candidates(v, 100, 60, scratch, c);
  ASSERT_EQ(c.size(), 1U);
  EXPECT_EQ(c.index[0], v.size() - 1);
  std::vector<std::uint8_t> dark(640, 10);
  find_candidates(dark, 100, 60, scratch, c);
  EXPECT_EQ(c.size(), 0U);
}

TEST(Candidates, DropIsolatedKeepsLinesAndLeavesNoState) {
  const std::array<std::size_t, 3> dims{20, 20, 20};
  std::vector<std::uint8_t> v(8000, 0);
  auto at = [&](std::size_t x, std::size_t y, std::size_t z) -> std::uint8_t& {
    return v[(z * 20 + y) * 20 + x];
  };
  for (std::size_t x = 2; x < 18; ++x) at(x, 10, 10) = 200;  // a line: 2 neighbours inside
  at(5, 3, 3) = 220;                                         // isolated voxels
  at(15, 16, 4) = 210;
  at(0, 0, 0) = 230;  // a corner, isolated too
  CandidateScratch scratch;
  std::vector<std::uint64_t> bitmap;
  for (int round = 0; round < 3; ++round) {  // the bitmap is left clean: same answer each time
    Candidates c;
    find_candidates(v, 100, 60, scratch, c);
    ASSERT_EQ(c.size(), 19U);
    drop_isolated(dims, 2, bitmap, c);
    EXPECT_EQ(c.size(), 14U) << "round " << round;  // the line without its two ends
    for (std::size_t k = 0; k < c.size(); ++k) EXPECT_EQ(c.value[k], 200);
    for (const std::uint64_t word : bitmap) ASSERT_EQ(word, 0U);
  }
}

TEST(Candidates, SumMatchesScalar) {
  std::vector<std::uint8_t> v(4096 * 3 + 77);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<std::uint8_t>((i * 37U) & 0xFFU);
  std::uint64_t s = 0;
  for (auto x : v) s += x;
  EXPECT_EQ(sum_voxels(v), s);
}

}  // namespace
}  // namespace sonoservo::detect
