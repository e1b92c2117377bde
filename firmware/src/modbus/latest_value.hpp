// Lock-free latest-value handoff between one writer thread and one reader thread: a triple
// buffer of a trivially copyable T. The writer fills its own slot and swaps it with the shared
// middle one; the reader swaps the middle slot for its own when it holds a fresh value. Both
// sides are wait-free (one atomic exchange), never block each other and never allocate; the
// reader sees the most recent complete value and never a torn one. Pure: std::atomic only.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace sonoservo::fw::modbus {

template <typename T>
class LatestValue {
  static_assert(std::is_trivially_copyable_v<T>, "LatestValue holds trivially copyable values");

 public:
  LatestValue() = default;
  /// All three slots start as `initial` (what the reader sees before the first publish).
  explicit LatestValue(const T& initial) {
    for (auto& s : slots_) s.value = initial;
  }

  /// Writer side: makes `v` the latest value.
  void publish(const T& v) {
    slots_[back_].value = v;
    const std::uint8_t prev =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = static_cast<std::uint8_t>(prev & kIndexMask);
  }

  /// Reader side: takes the latest value if one arrived since the last call (true), and
  /// returns the reader's current value in `out` either way.
  bool fetch(T& out) {
    bool fresh = false;
    if ((middle_.load(std::memory_order_relaxed) & kFresh) != 0) {
      const std::uint8_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = static_cast<std::uint8_t>(prev & kIndexMask);
      fresh = true;
    }
    out = slots_[front_].value;
    return fresh;
  }

 private:
  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;

  struct alignas(64) Slot {
    T value{};
  };

  std::array<Slot, 3> slots_{};
  alignas(64) std::atomic<std::uint8_t> middle_{1};
  alignas(64) std::uint8_t back_ = 0;   ///< writer-owned slot
  alignas(64) std::uint8_t front_ = 2;  ///< reader-owned slot
};

}  // namespace sonoservo::fw::modbus
