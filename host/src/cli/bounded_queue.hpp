// A bounded FIFO between two host threads: the producer pushes, the consumer drains everything
// queued; when full, the oldest is dropped and counted. For streams where every sample counts
// (energy readings, image pairs) but a stalled consumer must not grow memory without bound.
// Host threads only (a mutex), like latest_slot.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <vector>

namespace sonoservo::host {

template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : capacity_(capacity > 0 ? capacity : 1) {}
  void push(T v) {
    std::lock_guard<std::mutex> lock(m_);
    if (q_.size() >= capacity_) {
      q_.pop_front();
      ++dropped_;
    }
    q_.push_back(std::move(v));
  }
  /// Moves everything queued into `out` (replacing its contents), oldest first.
  void drain(std::vector<T>& out) {
    out.clear();
    std::lock_guard<std::mutex> lock(m_);
    for (T& v : q_) out.push_back(std::move(v));
    q_.clear();
  }
  /// Values dropped because the queue was full.
  std::uint64_t dropped() {
    std::lock_guard<std::mutex> lock(m_);
    return dropped_;
  }

 private:
  std::size_t capacity_;
  std::mutex m_;
  std::deque<T> q_;
  std::uint64_t dropped_ = 0;
};

}  // namespace sonoservo::host
