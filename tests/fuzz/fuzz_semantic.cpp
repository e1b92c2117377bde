// Structure-aware fuzz target: the input becomes the type and payload of a frame that is then
// sealed with a valid MAC and the next sequence number, so every input passes framing and
// authentication and reaches the payload decoder and its field checks.
//   byte 0: bit 7 = direction (0 host→controller, 1 controller→host), bits 0-6 pick the type
//   rest:   payload bytes (at most kMaxPayload)
// Oracle: whatever the receiver accepts must re-encode to the same bytes (messages with a
// packed quaternion: to bytes that decode to the same message), so decoder and encoder agree
// on what is valid.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_support.hpp"

namespace {

constexpr std::uint8_t kTypes[] = {0x01, 0x02, 0x03, 0x10, 0x11, 0x12, 0x13, 0x20, 0x21, 0x7E};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sonoservo::protocol;
  if (size == 0) return 0;
  const bool to_host = (data[0] & 0x80) != 0;
  const std::uint8_t type = kTypes[(data[0] & 0x7F) % sizeof kTypes];
  const std::span<const std::uint8_t> payload(data + 1, std::min(size - 1, kMaxPayload));

  sonoservo::fuzz::Session s;
  Endpoint& tx = to_host ? s.ctl : s.host;
  Endpoint& rx = to_host ? s.host : s.ctl;
  std::array<std::uint8_t, kMaxFrame> frame{}, reply{};
  const auto sent = tx.send_raw(type, payload, frame);
  sonoservo::fuzz::require(sent.ok());
  const auto r = rx.receive(std::span(frame.data(), sent.len), 1, reply);
  // Authentic by construction: never a framing or MAC verdict.
  sonoservo::fuzz::require(authenticated(r.error));
  if (!r.ok()) return 0;
  std::array<std::uint8_t, kMaxPayload> again{};
  std::size_t n = 0;
  sonoservo::fuzz::require(encode_payload(r.message, again, n).ok());
  if (type == static_cast<std::uint8_t>(MsgType::kGoal)) {
    Message back;
    sonoservo::fuzz::require(decode_payload(type, std::span(again.data(), n), back).ok());
    std::array<std::uint8_t, kMaxPayload> third{};
    std::size_t n3 = 0;
    sonoservo::fuzz::require(encode_payload(back, third, n3).ok() && n3 == n &&
                             std::memcmp(third.data(), again.data(), n) == 0);
  } else {
    sonoservo::fuzz::require(n == payload.size() &&
                             std::memcmp(again.data(), payload.data(), n) == 0);
  }
  return 0;
}
