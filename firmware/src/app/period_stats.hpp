// Loop period statistics over a window: fixed 1 µs histogram, no allocation (pure logic).
#pragma once

#include <array>
#include <cstdint>

#include "sonoservo/protocol/messages.hpp"

namespace sonoservo::fw {

class PeriodStats {
 public:
  static constexpr std::uint32_t kBins = 20000;  ///< 1 µs bins up to 20 ms; longer go in the last
  /// Records one measured period [ns]; `overrun` when the cycle missed its deadline.
  void add(std::int64_t period_ns, bool overrun);
  /// Percentiles of the last completed window, totals since start.
  [[nodiscard]] protocol::LoopStats snapshot() const;
  /// Closes the current window (computes its percentiles) and starts a new one. Costs a pass
  /// over the histogram: call it once per window (e.g. once a second), not every cycle.
  void roll_window();

 private:
  std::array<std::uint32_t, kBins> bins_{};
  std::uint32_t window_count_ = 0;
  std::uint32_t window_max_ns_ = 0;
  std::uint32_t overruns_ = 0;
  std::uint64_t cycles_ = 0;
  protocol::LoopStats last_{};
};

}  // namespace sonoservo::fw
