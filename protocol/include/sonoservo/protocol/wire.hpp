// Bounds-checked little-endian readers and writers over caller-owned byte spans.
// No allocation; every access is checked against the span and records overflow instead of
// writing or reading out of bounds (callers test ok() once at the end).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace sonoservo::protocol {

/// Writes little-endian fields into a fixed buffer.
class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) : out_(out) {}
  void u8(std::uint8_t v);
  void u16(std::uint16_t v);
  void u32(std::uint32_t v);
  void u64(std::uint64_t v);
  void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f32(float v);
  void bytes(std::span<const std::uint8_t> b);
  /// Bytes written so far.
  [[nodiscard]] std::size_t size() const { return pos_; }
  /// False once any write did not fit.
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  std::uint8_t* reserve(std::size_t n);
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

/// Reads little-endian fields from a byte span; reads past the end yield 0 and clear ok().
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  std::uint8_t u8();
  std::uint16_t u16();
  std::uint32_t u32();
  std::uint64_t u64();
  std::int16_t i16() { return static_cast<std::int16_t>(u16()); }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  float f32();
  void bytes(std::span<std::uint8_t> out);
  [[nodiscard]] std::size_t remaining() const { return in_.size() - pos_; }
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  const std::uint8_t* take(std::size_t n);
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

/// Little-endian loads and stores on raw pointers (caller guarantees the bytes exist).
inline std::uint16_t load_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t load_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline void store_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void store_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace sonoservo::protocol
