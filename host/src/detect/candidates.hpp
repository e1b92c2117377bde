// Candidate voxels for the shaft: the brightest few thousand voxels of a volume, found without a
// full histogram (docs/detection.md, "Candidates").
//
// Pass 1 reads every voxel once and keeps the maximum of each run of kRunLength voxels: a loop
// the compiler vectorises (byte maxima), about as fast as summing the volume. The histogram of
// those run maxima (one entry per run) bounds from below how many voxels lie above each grey
// level, so the level at which at most `max_candidates` runs are "hot" is found from it. Pass 2
// reads only the hot runs and keeps their voxels at or above that level; if that is still more
// than `max_candidates`, the level is raised on the histogram of the kept voxels.
//
// Pure logic, no allocation once the buffers have grown to the volume's size.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace sonoservo::detect {

inline constexpr std::size_t kRunLength = 64;  ///< voxels per run of pass 1

/// Voxels at or above `threshold`, as linear indices (x fastest) with their grey levels.
struct Candidates {
  std::vector<std::uint32_t> index;
  std::vector<std::uint8_t> value;
  std::uint8_t threshold = 255;
  std::size_t hot_runs = 0;  ///< runs read in pass 2
  std::size_t size() const { return index.size(); }
};

struct CandidateScratch {
  std::vector<std::uint8_t> run_max;
};

/// Fills `out` with about `max_candidates` of the brightest voxels (never below
/// `min_threshold`; ties at the chosen level are all kept, up to 2·max_candidates).
void find_candidates(std::span<const std::uint8_t> voxels, std::size_t max_candidates,
                     std::uint8_t min_threshold, CandidateScratch& scratch, Candidates& out);

/// Keeps only the candidates with at least `min_neighbours` other candidates among their 26
/// neighbours (`dims`: the volume's). A shaft's surface is a connected band of bright voxels;
/// a speckle peak above the level is a single voxel and a point scatterer a blob of a few, and
/// at depth, where attenuation dims the shaft, they outnumber it. `bitmap` is scratch memory
/// (one bit per voxel, left all zero on return).
void drop_isolated(const std::array<std::size_t, 3>& dims, int min_neighbours,
                   std::vector<std::uint64_t>& bitmap, Candidates& c);

/// Sum of all voxels: the "only read the volume" baseline of bench_tracking.
std::uint64_t sum_voxels(std::span<const std::uint8_t> voxels);

}  // namespace sonoservo::detect
