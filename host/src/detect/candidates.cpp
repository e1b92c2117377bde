// Candidate voxels (candidates.hpp). The two inner loops are written so that GCC and Clang
// vectorise them at -O2/-O3 (fixed trip count, byte max / widening sum, no early exit); no
// intrinsics, so the code stays portable.
#include "detect/candidates.hpp"

#include <algorithm>

namespace sonoservo::detect {
namespace {

std::uint8_t run_maximum(const std::uint8_t* p) {
  std::uint8_t m = 0;
  for (std::size_t i = 0; i < kRunLength; ++i) m = std::max(m, p[i]);
  return m;
}

/// Smallest level ≥ floor at which at most `budget` entries of `hist` are at or above it.
std::uint8_t level_for_budget(const std::array<std::size_t, 256>& hist, std::size_t budget,
                              std::uint8_t floor) {
  std::size_t above = 0;
  int level = 256;
  for (int g = 255; g >= floor; --g) {
    if (above + hist[static_cast<std::size_t>(g)] > budget) break;
    above += hist[static_cast<std::size_t>(g)];
    level = g;
  }
  // level == 256: even the top level alone is over budget; keep the top level (ties kept).
  if (level == 256) {
    for (int g = 255; g >= floor; --g) {
      if (hist[static_cast<std::size_t>(g)] > 0) return static_cast<std::uint8_t>(g);
    }
    return 255;
  }
  return static_cast<std::uint8_t>(level);
}

}  // namespace

std::uint64_t sum_voxels(std::span<const std::uint8_t> voxels) {
  std::uint64_t total = 0;
  const std::size_t n = voxels.size();
  const std::uint8_t* p = voxels.data();
  std::size_t i = 0;
  // Blocks of 4096 bytes summed in 32 bits (cannot overflow: 4096·255 < 2³²), which vectorises.
  for (; i + 4096 <= n; i += 4096) {
    std::uint32_t s = 0;
    for (std::size_t k = 0; k < 4096; ++k) s += p[i + k];
    total += s;
  }
  for (; i < n; ++i) total += p[i];
  return total;
}

void find_candidates(std::span<const std::uint8_t> voxels, std::size_t max_candidates,
                     std::uint8_t min_threshold, CandidateScratch& scratch, Candidates& out) {
  out.index.clear();
  out.value.clear();
  out.threshold = 255;
  out.hot_runs = 0;
  const std::size_t n = voxels.size();
  const std::size_t runs = n / kRunLength;
  const std::uint8_t* p = voxels.data();
  scratch.run_max.resize(runs + 1);

  std::array<std::size_t, 256> hist{};
  for (std::size_t r = 0; r < runs; ++r) {
    const std::uint8_t m = run_maximum(p + r * kRunLength);
    scratch.run_max[r] = m;
    ++hist[m];
  }
  // The tail (n not a multiple of the run length) is one more, shorter run.
  std::uint8_t tail_max = 0;
  for (std::size_t i = runs * kRunLength; i < n; ++i) tail_max = std::max(tail_max, p[i]);
  scratch.run_max[runs] = tail_max;
  ++hist[tail_max];

  // A zero voxel is never a candidate (drop_isolated marks dropped candidates with 0).
  const std::uint8_t level =
      level_for_budget(hist, max_candidates, std::max<std::uint8_t>(1, min_threshold));
  std::array<std::size_t, 256> kept{};
  for (std::size_t r = 0; r <= runs; ++r) {
    if (scratch.run_max[r] < level) continue;
    ++out.hot_runs;
    const std::size_t begin = r * kRunLength;
    const std::size_t end = std::min(n, begin + kRunLength);
    for (std::size_t i = begin; i < end; ++i) {
      if (p[i] < level) continue;
      out.index.push_back(static_cast<std::uint32_t>(i));
      out.value.push_back(p[i]);
      ++kept[p[i]];
    }
  }
  out.threshold = level;
  if (out.size() <= max_candidates) return;

  // Too many voxels in the hot runs: raise the level on their own histogram and compact.
  const std::uint8_t level2 = level_for_budget(kept, max_candidates, level);
  std::size_t w = 0;
  const std::size_t cap = 2 * max_candidates;
  for (std::size_t k = 0; k < out.size() && w < cap; ++k) {
    if (out.value[k] < level2) continue;
    out.index[w] = out.index[k];
    out.value[w] = out.value[k];
    ++w;
  }
  out.index.resize(w);
  out.value.resize(w);
  out.threshold = level2;
}

void drop_isolated(const std::array<std::size_t, 3>& dims, int min_neighbours,
                   std::vector<std::uint64_t>& bitmap, Candidates& c) {
  const std::size_t nx = dims[0];
  const std::size_t ny = dims[1];
  const std::size_t nz = dims[2];
  const std::size_t nxy = nx * ny;
  const std::size_t words = (nxy * nz + 63) / 64;
  if (bitmap.size() < words) bitmap.assign(words, 0);
  auto test = [&](std::size_t i) { return ((bitmap[i >> 6U] >> (i & 63U)) & 1U) != 0; };
  for (const std::uint32_t i : c.index) bitmap[i >> 6U] |= std::uint64_t{1} << (i & 63U);
  std::size_t w = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::size_t i = c.index[k];
    const std::size_t z = i / nxy;
    const std::size_t y = (i - z * nxy) / nx;
    const std::size_t x = i - z * nxy - y * nx;
    int n = 0;
    for (int dz = -1; dz <= 1 && n < min_neighbours; ++dz) {
      if ((dz < 0 && z == 0) || (dz > 0 && z + 1 >= nz)) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        if ((dy < 0 && y == 0) || (dy > 0 && y + 1 >= ny)) continue;
        for (int dx = -1; dx <= 1; ++dx) {
          if ((dx < 0 && x == 0) || (dx > 0 && x + 1 >= nx)) continue;
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const std::size_t j = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(i) + dx +
                                                         dy * static_cast<std::ptrdiff_t>(nx) +
                                                         dz * static_cast<std::ptrdiff_t>(nxy));
          n += test(j) ? 1 : 0;
        }
      }
    }
    if (n < min_neighbours) c.value[k] = 0;  // dropped (kept values are ≥ 1: the level)
  }
  // Clear the bits that were set (cheaper than clearing the whole bitmap), then compact.
  for (const std::uint32_t i : c.index) bitmap[i >> 6U] = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.value[k] == 0) continue;
    c.index[w] = c.index[k];
    c.value[w] = c.value[k];
    ++w;
  }
  c.index.resize(w);
  c.value.resize(w);
}

}  // namespace sonoservo::detect
