// Simulation truth: the simulated plant's true joint state, handed from sonoservo-ctl's
// real-time loop to another process (`sonoservo sim world`) through a shared-memory file, without
// a lock, an allocation or a system call in the loop.
//
// One writer (the controller), any number of readers. The file is a seqlock: a header (magic,
// version, size, board id), a sequence counter (0: nothing published yet; odd: a write is in
// progress) and the latest sample stored as 64-bit atomic words. The writer bumps the sequence to
// odd, stores the words, and bumps it to even; a reader copies the words and keeps the copy only
// when the sequence was the same even value before and after. Nothing is queued: a reader sees
// the latest sample, and a slow reader misses samples (the `cycle` field tells how many).
//
// Put the file on a tmpfs (/dev/shm) for a page-fault-free loop: on a disk file system the
// kernel's writeback write-protects the dirty page now and then, and the next publish() then
// takes a minor page fault (SimTruthWriter::on_tmpfs() tells).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace sonoservo::protocol_io {

inline constexpr std::size_t kSimTruthMaxJoints = 8;
/// "SSVTRUTH" as a little-endian 64-bit word: the file's first 8 bytes.
inline constexpr std::uint64_t kSimTruthMagic = 0x4854555254565353ULL;
/// Layout version (header offset 8, uint32); a reader refuses any other.
inline constexpr std::uint32_t kSimTruthVersion = 1;
/// The whole file [bytes] (header offset 12, uint32); a reader refuses any other size.
inline constexpr std::size_t kSimTruthFileBytes = 256;

namespace detail {
struct SimTruthFile;  ///< the mapped layout (sim_truth.cpp)
}  // namespace detail

/// One cycle's truth.
struct SimTruthSample {
  std::int64_t time_ns = 0;    ///< the plant's time, controller CLOCK_MONOTONIC [ns]
  std::uint64_t cycle = 0;     ///< controller cycle index (1 = the first cycle)
  std::uint32_t n_joints = 0;  ///< joints in use (≤ kSimTruthMaxJoints)
  /// True joint positions [rad or mm]: the plant's, not the quantised encoder's.
  std::array<double, kSimTruthMaxJoints> position{};
  /// True joint velocities [rad/s or mm/s].
  std::array<double, kSimTruthMaxJoints> velocity{};
};

/// The controller's side.
class SimTruthWriter {
 public:
  SimTruthWriter() = default;
  SimTruthWriter(const SimTruthWriter&) = delete;
  SimTruthWriter& operator=(const SimTruthWriter&) = delete;
  /// Marks the file closed for readers, unmaps it and removes it (if `path` still names it).
  ~SimTruthWriter();

  /// Start-up (allocates, system calls): creates the file at `path` with nothing published yet,
  /// maps it and touches its page. An existing file at `path` is replaced atomically (rename), so
  /// a reader still mapping an old one keeps a valid mapping. `board_id` goes in the header for
  /// readers to check. False with a sentence naming the path and the cause.
  bool open(const std::string& path, std::uint32_t board_id, std::string& error);
  [[nodiscard]] bool is_open() const { return file_ != nullptr; }
  /// Whether the file lies on a tmpfs (see the top of this header); false when not open.
  [[nodiscard]] bool on_tmpfs() const { return on_tmpfs_; }

  /// Real-time safe: no allocation, no system call, no lock, wait-free. n_joints is clamped to
  /// kSimTruthMaxJoints. Does nothing when not open. One thread only.
  void publish(const SimTruthSample& s) noexcept;
  /// Samples published since open().
  [[nodiscard]] std::uint64_t published() const { return published_; }

 private:
  void close() noexcept;

  detail::SimTruthFile* file_ = nullptr;
  std::string path_;
  std::uint64_t dev_ = 0;  ///< the file's device and inode, to remove only our own file
  std::uint64_t ino_ = 0;
  std::uint64_t seq_ = 0;
  std::uint64_t published_ = 0;
  bool on_tmpfs_ = false;
};

/// The simulator's side (any thread; read() is const and lock-free).
class SimTruthReader {
 public:
  SimTruthReader() = default;
  SimTruthReader(const SimTruthReader&) = delete;
  SimTruthReader& operator=(const SimTruthReader&) = delete;
  SimTruthReader(SimTruthReader&& o) noexcept;
  SimTruthReader& operator=(SimTruthReader&& o) noexcept;
  ~SimTruthReader();

  /// Maps the file at `path` read-only. False with a sentence when it is missing, unreadable,
  /// of the wrong size, or not a sim-truth file of this version.
  bool open(const std::string& path, std::string& error);
  [[nodiscard]] bool is_open() const { return file_ != nullptr; }
  /// The board id the writer put in the header (0 when not open).
  [[nodiscard]] std::uint32_t board_id() const;

  /// Latest consistent sample; false when none published yet, when not open, or after
  /// `max_retries` torn reads (the writer kept overwriting it).
  bool read(SimTruthSample& out, int max_retries = 100) const;
  /// True once the writer has closed the file (the controller exited); the last sample stays
  /// readable.
  [[nodiscard]] bool writer_closed() const;

 private:
  void close() noexcept;

  const detail::SimTruthFile* file_ = nullptr;
};

}  // namespace sonoservo::protocol_io
