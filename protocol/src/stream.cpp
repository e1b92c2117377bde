#include "sonoservo/protocol/stream.hpp"

#include <algorithm>
#include <cstring>

#include "sonoservo/protocol/wire.hpp"

namespace sonoservo::protocol {

std::size_t StreamDeframer::feed(std::span<const std::uint8_t> in) {
  if (head_ > 0 && buf_.size() - tail_ < in.size() && candidate_ == 0) {
    std::memmove(buf_.data(), buf_.data() + head_, tail_ - head_);
    tail_ -= head_;
    head_ = 0;
  }
  const std::size_t n = std::min(in.size(), buf_.size() - tail_);
  if (n > 0) std::memcpy(buf_.data() + tail_, in.data(), n);
  tail_ += n;
  counters_.bytes_in += n;
  counters_.overflow_bytes += in.size() - n;
  return n;
}

void StreamDeframer::drop(std::size_t n, bool garbage) {
  head_ += n;
  if (garbage) counters_.garbage_bytes += n;
  if (head_ == tail_) head_ = tail_ = 0;
}

std::span<const std::uint8_t> StreamDeframer::next() {
  if (candidate_ != 0) return {buf_.data() + head_, candidate_};
  while (tail_ > head_) {
    const std::uint8_t* p = buf_.data() + head_;
    const std::size_t avail = tail_ - head_;
    // Skip to the next possible magic.
    const auto* m = static_cast<const std::uint8_t*>(std::memchr(p, kMagic[0], avail));
    if (m == nullptr) {
      drop(avail, true);
      break;
    }
    if (m != p) {
      drop(static_cast<std::size_t>(m - p), true);
      continue;
    }
    if (avail < 2) break;
    if (p[1] != kMagic[1]) {
      drop(1, true);
      continue;
    }
    if (avail < 4) break;
    if (p[2] < kVersionMin || p[2] > kVersionMax) {
      ++counters_.bad_headers;
      drop(1, true);
      continue;
    }
    if (avail < kHeaderSize) break;
    const std::size_t payload_len = load_u16(p + 4);
    if (payload_len > kMaxPayload) {
      ++counters_.bad_headers;
      drop(1, true);
      continue;
    }
    const std::size_t frame = kHeaderSize + payload_len + kTagSize;
    if (avail < frame) {
      if (head_ > 0 && buf_.size() - head_ < frame) {
        // Make room for the rest of this frame.
        std::memmove(buf_.data(), p, avail);
        head_ = 0;
        tail_ = avail;
      }
      break;
    }
    candidate_ = frame;
    ++counters_.candidates;
    return {buf_.data() + head_, frame};
  }
  return {};
}

void StreamDeframer::consume(bool accepted) {
  if (candidate_ == 0) return;
  if (accepted) {
    drop(candidate_, false);
  } else {
    ++counters_.rejected;
    drop(1, true);
  }
  candidate_ = 0;
}

}  // namespace sonoservo::protocol
