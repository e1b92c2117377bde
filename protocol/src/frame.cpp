#include "sonoservo/protocol/frame.hpp"

#include "sonoservo/protocol/wire.hpp"

namespace sonoservo::protocol {

Header read_header(std::span<const std::uint8_t> b) {
  Header h;
  h.version = b[2];
  h.type = b[3];
  h.payload_len = load_u16(&b[4]);
  h.session_id = load_u32(&b[6]);
  h.seq = load_u32(&b[10]);
  return h;
}

FrameError check_datagram(std::span<const std::uint8_t> bytes, Header& h) {
  if (bytes.size() < kMinFrame) return FrameError::kShort;
  h = read_header(bytes);
  if (bytes[0] != kMagic[0] || bytes[1] != kMagic[1]) return FrameError::kBadMagic;
  if (h.version < kVersionMin || h.version > kVersionMax) return FrameError::kBadVersion;
  if (h.payload_len > kMaxPayload) return FrameError::kBadLength;
  const std::size_t expect = kHeaderSize + h.payload_len + kTagSize;
  if (bytes.size() < expect) return FrameError::kBadLength;
  if (bytes.size() > expect) return FrameError::kLong;
  return FrameError::kNone;
}

std::size_t seal_in_place(const Header& h, const MacKey& key, std::span<std::uint8_t> out) {
  std::uint8_t* p = out.data();
  p[0] = kMagic[0];
  p[1] = kMagic[1];
  p[2] = h.version;
  p[3] = h.type;
  store_u16(p + 4, h.payload_len);
  store_u32(p + 6, h.session_id);
  store_u32(p + 10, h.seq);
  const std::size_t body = kHeaderSize + h.payload_len;
  key.compute(out.first(body), out.subspan(body).first<kTagSize>());
  return body + kTagSize;
}

bool verify_frame(std::span<const std::uint8_t> frame, const MacKey& key) {
  const std::size_t body = frame.size() - kTagSize;
  return key.verify(frame.first(body), frame.subspan(body).first<kTagSize>());
}

}  // namespace sonoservo::protocol
