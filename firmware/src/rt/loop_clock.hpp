// Periodic wake-ups on absolute deadlines (clock_nanosleep, CLOCK_MONOTONIC, TIMER_ABSTIME), so
// the period does not drift with the time each cycle takes (OS shell).
#pragma once

#include <cstdint>

namespace sonoservo::fw {

class LoopClock {
 public:
  explicit LoopClock(std::int64_t period_ns) : period_ns_(period_ns) {}
  /// CLOCK_MONOTONIC now [ns].
  static std::int64_t now_ns();
  /// Sets the first deadline one period from now.
  void start();
  /// Sleeps until the next deadline and returns the wake-up time [ns]. `overrun` is set when the
  /// deadline had already passed on entry; missed deadlines are skipped, not caught up.
  std::int64_t wait(bool& overrun);
  [[nodiscard]] std::int64_t deadline_ns() const { return deadline_ns_; }
  [[nodiscard]] std::int64_t period_ns() const { return period_ns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t deadline_ns_ = 0;
};

}  // namespace sonoservo::fw
