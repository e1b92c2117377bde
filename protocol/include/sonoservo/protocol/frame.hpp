// Frame layout: header (14 bytes) ‖ payload ‖ tag (16 bytes), tag = MAC over header ‖ payload.
//   off size field
//     0    2 magic "SV" (0x53 0x56)
//     2    1 version
//     3    1 type (MsgType)
//     4    2 payload_len (u16 LE, ≤ kMaxPayload)
//     6    4 session_id (u32 LE, 0 during the handshake)
//    10    4 seq (u32 LE, per direction and session, starts at 1)
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "sonoservo/protocol/mac.hpp"
#include "sonoservo/protocol/types.hpp"

namespace sonoservo::protocol {

struct Header {
  std::uint8_t version = kVersionMax;
  std::uint8_t type = 0;
  std::uint16_t payload_len = 0;
  std::uint32_t session_id = 0;
  std::uint32_t seq = 0;
};

/// Structural problems a frame can have before its MAC is checked.
enum class FrameError : std::uint8_t {
  kNone = 0,
  kShort,       ///< fewer bytes than header + tag
  kLong,        ///< more bytes than header + payload_len + tag, or than kMaxFrame
  kBadMagic,    ///< first two bytes are not "SV"
  kBadVersion,  ///< version byte not in [kVersionMin, kVersionMax]
  kBadLength,   ///< payload_len above kMaxPayload, or more than the bytes present
};

/// Reads the header fields of bytes[0..kHeaderSize) without any check (bytes.size() ≥ 14).
Header read_header(std::span<const std::uint8_t> bytes);

/// Checks a complete datagram's structure; fills `h` when at least the header is present.
FrameError check_datagram(std::span<const std::uint8_t> bytes, Header& h);

/// Writes header and tag around a payload already placed at out[kHeaderSize..]. Returns the
/// frame size. `out` must hold kHeaderSize + h.payload_len + kTagSize bytes.
std::size_t seal_in_place(const Header& h, const MacKey& key, std::span<std::uint8_t> out);

/// Verifies the tag of a structurally valid frame.
bool verify_frame(std::span<const std::uint8_t> frame, const MacKey& key);

}  // namespace sonoservo::protocol
