#include "app/period_stats.hpp"

#include <algorithm>

namespace sonoservo::fw {

void PeriodStats::add(std::int64_t period_ns, bool overrun) {
  const std::int64_t clamped = std::clamp<std::int64_t>(period_ns, 0, 0xFFFFFFFF);
  const auto ns = static_cast<std::uint32_t>(clamped);
  ++bins_[std::min<std::uint32_t>(ns / 1000U, kBins - 1)];
  ++window_count_;
  window_max_ns_ = std::max(window_max_ns_, ns);
  ++cycles_;
  if (overrun) ++overruns_;
}

protocol::LoopStats PeriodStats::snapshot() const {
  protocol::LoopStats s = last_;
  s.overruns = overruns_;
  s.cycles = cycles_;
  return s;
}

void PeriodStats::roll_window() {
  protocol::LoopStats s;
  s.period_max_ns = window_max_ns_;
  s.overruns = overruns_;
  s.cycles = cycles_;
  if (window_count_ == 0) return;
  const std::uint64_t p50 = (static_cast<std::uint64_t>(window_count_) * 50 + 99) / 100;
  const std::uint64_t p99 = (static_cast<std::uint64_t>(window_count_) * 99 + 99) / 100;
  std::uint64_t seen = 0;
  bool have50 = false;
  for (std::uint32_t i = 0; i < kBins; ++i) {
    seen += bins_[i];
    // Report the bin's upper edge, capped at the measured maximum.
    const std::uint32_t edge = std::min(window_max_ns_, (i + 1) * 1000U);
    if (!have50 && seen >= p50) {
      s.period_p50_ns = edge;
      have50 = true;
    }
    if (seen >= p99) {
      s.period_p99_ns = edge;
      break;
    }
  }
  last_ = s;
  bins_.fill(0);
  window_count_ = 0;
  window_max_ns_ = 0;
}

}  // namespace sonoservo::fw
