// A fixed-capacity, NUL-terminated text buffer with allocation-free appends (fault messages
// written on the real-time side, and carried in trivially copyable snapshots). Text beyond the
// capacity is cut. Pure.
#pragma once

#include <array>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace sonoservo::fw::modbus {

template <std::size_t Capacity>
struct FixedText {
  std::array<char, Capacity + 1> chars{};
  std::size_t size = 0;

  void clear() {
    size = 0;
    chars[0] = '\0';
  }
  [[nodiscard]] std::string_view view() const { return {chars.data(), size}; }
  [[nodiscard]] bool empty() const { return size == 0; }

  FixedText& append(std::string_view s) {
    for (const char c : s) {
      if (size >= Capacity) break;
      chars[size++] = c;
    }
    chars[size] = '\0';
    return *this;
  }
  FixedText& append_int(std::int64_t v) {
    std::array<char, 24> buf{};
    const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    return append(std::string_view(buf.data(), static_cast<std::size_t>(r.ptr - buf.data())));
  }
  FixedText& append_hex(std::uint32_t v) {
    std::array<char, 12> buf{};
    const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v, 16);
    append("0x");
    return append(std::string_view(buf.data(), static_cast<std::size_t>(r.ptr - buf.data())));
  }
};

}  // namespace sonoservo::fw::modbus
