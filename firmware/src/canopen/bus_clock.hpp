// The clock CanopenBus::init() waits on at start-up: the controller passes the real monotonic
// clock, tests a simulated one that also steps their scripted drives. Not used in the cycle
// (begin_cycle/end_cycle take the time as an argument).
#pragma once

#include <cstdint>

namespace sonoservo::canopen {

struct BusClock {
  virtual ~BusClock() = default;
  /// Monotonic time [ns].
  virtual std::int64_t now_ns() = 0;
  /// Blocks for about `ns` [ns] (start-up only).
  virtual void sleep_ns(std::int64_t ns) = 0;
};

}  // namespace sonoservo::canopen
