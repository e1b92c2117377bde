#include "modbus/round_stats.hpp"

#include <algorithm>

namespace sonoservo::fw::modbus {

void RoundStats::add(std::int64_t round_ns) {
  ring_[count_ % kWindow] = round_ns;
  ++count_;
  max_ns_ = std::max(max_ns_, round_ns);
}

std::int64_t RoundStats::median_ns() const {
  if (count_ == 0) return 0;
  const std::size_t n = count_ < kWindow ? static_cast<std::size_t>(count_) : kWindow;
  std::array<std::int64_t, kWindow> copy = ring_;
  const auto mid = copy.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(copy.begin(), mid, copy.begin() + static_cast<std::ptrdiff_t>(n));
  return *mid;
}

void RoundStats::reset() {
  count_ = 0;
  max_ns_ = 0;
}

}  // namespace sonoservo::fw::modbus
