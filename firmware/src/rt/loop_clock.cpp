#include "rt/loop_clock.hpp"

#include <cerrno>
#include <ctime>

namespace sonoservo::fw {
namespace {
timespec to_timespec(std::int64_t ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}
}  // namespace

std::int64_t LoopClock::now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void LoopClock::start() {
  deadline_ns_ = now_ns() + period_ns_;
}

std::int64_t LoopClock::wait(bool& overrun) {
  const std::int64_t before = now_ns();
  overrun = before > deadline_ns_;
  if (overrun) {
    // Skip the missed periods so one long cycle does not cause a burst of short ones.
    const std::int64_t missed = (before - deadline_ns_) / period_ns_ + 1;
    deadline_ns_ += missed * period_ns_;
  }
  const timespec ts = to_timespec(deadline_ns_);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  const std::int64_t woke = now_ns();
  deadline_ns_ += period_ns_;
  return woke;
}

}  // namespace sonoservo::fw
