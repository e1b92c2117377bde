// Statistics of Modbus I/O round times: count, maximum, and the median of the last kWindow
// rounds. Fixed capacity, no allocation. Pure.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace sonoservo::fw::modbus {

class RoundStats {
 public:
  static constexpr std::size_t kWindow = 1024;

  /// Records one round's duration [ns].
  void add(std::int64_t round_ns);
  [[nodiscard]] std::uint64_t count() const { return count_; }
  /// Longest round since construction or reset() [ns]; 0 before the first.
  [[nodiscard]] std::int64_t max_ns() const { return max_ns_; }
  /// Median of the last min(count, kWindow) rounds [ns] (upper median); 0 before the first.
  [[nodiscard]] std::int64_t median_ns() const;
  void reset();

 private:
  std::array<std::int64_t, kWindow> ring_{};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

}  // namespace sonoservo::fw::modbus
