#include "sonoservo/protocol/wire.hpp"

#include <bit>
#include <cstring>

namespace sonoservo::protocol {

std::uint8_t* Writer::reserve(std::size_t n) {
  if (!ok_ || out_.size() - pos_ < n) {
    ok_ = false;
    return nullptr;
  }
  std::uint8_t* p = out_.data() + pos_;
  pos_ += n;
  return p;
}

void Writer::u8(std::uint8_t v) {
  if (auto* p = reserve(1)) p[0] = v;
}
void Writer::u16(std::uint16_t v) {
  if (auto* p = reserve(2)) store_u16(p, v);
}
void Writer::u32(std::uint32_t v) {
  if (auto* p = reserve(4)) store_u32(p, v);
}
void Writer::u64(std::uint64_t v) {
  if (auto* p = reserve(8)) {
    for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
}
void Writer::f32(float v) {
  u32(std::bit_cast<std::uint32_t>(v));
}
void Writer::bytes(std::span<const std::uint8_t> b) {
  if (b.empty()) return;
  if (auto* p = reserve(b.size())) std::memcpy(p, b.data(), b.size());
}

const std::uint8_t* Reader::take(std::size_t n) {
  if (!ok_ || in_.size() - pos_ < n) {
    ok_ = false;
    return nullptr;
  }
  const std::uint8_t* p = in_.data() + pos_;
  pos_ += n;
  return p;
}

std::uint8_t Reader::u8() {
  const auto* p = take(1);
  return p != nullptr ? p[0] : 0;
}
std::uint16_t Reader::u16() {
  const auto* p = take(2);
  return p != nullptr ? load_u16(p) : 0;
}
std::uint32_t Reader::u32() {
  const auto* p = take(4);
  return p != nullptr ? load_u32(p) : 0;
}
std::uint64_t Reader::u64() {
  const auto* p = take(8);
  if (p == nullptr) return 0;
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}
float Reader::f32() {
  return std::bit_cast<float>(u32());
}
void Reader::bytes(std::span<std::uint8_t> out) {
  if (out.empty()) return;
  const auto* p = take(out.size());
  if (p != nullptr) {
    std::memcpy(out.data(), p, out.size());
  } else {
    std::memset(out.data(), 0, out.size());
  }
}

}  // namespace sonoservo::protocol
