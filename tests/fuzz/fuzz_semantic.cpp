// Structure-aware fuzz target: the input becomes the type and payload of a frame that is then
// sealed with a valid MAC and the next sequence number, so every input passes framing and
// authentication and reaches the payload decoder and its field checks.
//   byte 0: bit 7 = direction (0 host→controller, 1 controller→host), bits 0-6 pick the type
//   rest:   payload bytes (at most kMaxPayload)
// Oracle: whatever the receiver accepts, the encoder accepts too, and it re-encodes to the same
// bytes. GOAL's packed quaternion may re-pack differently (when two components tie, either may
// be dropped), so for GOAL the re-decoded message must equal the first one, with the
// orientation the same rotation to within the packing resolution.
#include <algorithm>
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
    const Goal& a = std::get<Goal>(r.message);
    const Goal& b = std::get<Goal>(back);
    sonoservo::fuzz::require(
        a.goal_id == b.goal_id && a.sample_time_ns == b.sample_time_ns && a.frame == b.frame &&
        a.target_valid == b.target_valid && a.has_orientation == b.has_orientation &&
        a.position_mm == b.position_mm && a.speed_limit_mm_s == b.speed_limit_mm_s);
    double dm = 0.0, dp = 0.0;  // chord distance between q and ±q'
    for (std::size_t i = 0; i < 4; ++i) {
      const double x = a.orientation_wxyz[i], y = b.orientation_wxyz[i];
      dm += (x - y) * (x - y);
      dp += (x + y) * (x + y);
    }
    sonoservo::fuzz::require(std::min(dm, dp) < 1e-8);  // < ~2e-4 rad
  } else {
    sonoservo::fuzz::require(n == payload.size() &&
                             std::memcmp(again.data(), payload.data(), n) == 0);
  }
  return 0;
}
