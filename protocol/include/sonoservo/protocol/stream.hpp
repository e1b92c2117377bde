// Deframer for byte streams (serial line, TCP): finds frames in a stream that may contain
// garbage, partial frames or corrupted bytes, and resynchronises on the next "SV" magic.
// Fixed buffer, no allocation. Usage:
//   d.feed(bytes);
//   for (auto f = d.next(); !f.empty(); f = d.next()) {
//     auto r = endpoint.receive(f, now, reply);
//     d.consume(authenticated(r.error));  // an unauthenticated candidate may be garbage that
//   }                                      // looks like a header: skip one byte only
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "sonoservo/protocol/types.hpp"

namespace sonoservo::protocol {

struct StreamCounters {
  std::uint64_t bytes_in = 0;
  std::uint64_t garbage_bytes = 0;   ///< bytes skipped while looking for a frame
  std::uint64_t candidates = 0;      ///< complete frames handed out by next()
  std::uint64_t rejected = 0;        ///< candidates the caller refused (resync by one byte)
  std::uint64_t bad_headers = 0;     ///< magic found but version or length impossible
  std::uint64_t overflow_bytes = 0;  ///< bytes feed() could not take (buffer full)
};

class StreamDeframer {
 public:
  /// Appends bytes; returns how many were taken. Fewer than given only when the buffer holds a
  /// complete frame not yet consumed: call next()/consume() and feed the rest.
  std::size_t feed(std::span<const std::uint8_t> in);
  /// The next complete candidate frame, or an empty span when more bytes are needed.
  /// The span stays valid until consume() or feed().
  std::span<const std::uint8_t> next();
  /// Releases the candidate returned by next(): accepted drops the whole frame, a rejected one
  /// drops only its first byte so a real frame hidden inside it is still found.
  void consume(bool accepted);
  /// Bytes buffered and not yet framed.
  [[nodiscard]] std::size_t buffered() const { return tail_ - head_; }
  [[nodiscard]] const StreamCounters& counters() const { return counters_; }

 private:
  void drop(std::size_t n, bool garbage);
  std::array<std::uint8_t, 2 * kMaxFrame> buf_{};
  std::size_t head_ = 0;
  std::size_t tail_ = 0;
  std::size_t candidate_ = 0;  ///< size of the frame last returned by next(), 0 = none
  StreamCounters counters_;
};

}  // namespace sonoservo::protocol
