// Fuzz target: the stream deframer fed arbitrary bytes in arbitrary chunks. The first byte of
// the input chooses the chunk size. Real frames embedded by the fuzzer (from the seed corpus)
// must still be found.
#include <array>
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "sonoservo/protocol/stream.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sonoservo;
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 97;
  ++data;
  --size;
  fuzz::Session s;
  protocol::StreamDeframer d;
  std::array<std::uint8_t, protocol::kMaxFrame> reply{};
  std::size_t off = 0;
  std::size_t rounds = 0;
  while (off < size) {
    fuzz::require(++rounds < 100000);  // every round makes progress
    const std::size_t n = std::min(chunk, size - off);
    off += d.feed(std::span(data + off, n));
    for (auto f = d.next(); !f.empty(); f = d.next()) {
      fuzz::require(f.size() >= protocol::kMinFrame && f.size() <= protocol::kMaxFrame);
      const auto r = s.ctl.receive(f, 1, reply);
      d.consume(protocol::authenticated(r.error));
    }
    fuzz::require(d.buffered() <= 2 * protocol::kMaxFrame);
  }
  return 0;
}
