// Fuzz target: any bytes as one datagram, to both roles of an open session.
#include <array>
#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sonoservo;
  fuzz::Session s;
  std::array<std::uint8_t, protocol::kMaxFrame> reply{};
  const std::span<const std::uint8_t> in(data, size);
  const auto before = s.ctl.counters().rx_frames;
  const auto r = s.ctl.receive(in, 1, reply);
  fuzz::require(s.ctl.counters().rx_frames == before + 1);
  fuzz::require(r.reply_len <= protocol::kMaxFrame);
  // Without the key nothing gets through to the application.
  fuzz::require(!r.has_message);
  const auto h = s.host.receive(in, 1, reply);
  fuzz::require(!h.has_message);
  return 0;
}
