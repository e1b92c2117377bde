// Fixed-capacity text for messages built inside the 1 ms cycle (the buses' fault sentences):
// appends never allocate and silently truncate at the capacity; trivially copyable, so it can
// travel in lock-free snapshots. Pure.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace sonoservo::fw {

template <std::size_t Capacity>
class FixedText {
 public:
  [[nodiscard]] std::string_view view() const { return {chars_.data(), size_}; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  void clear() { size_ = 0; }

  FixedText& add(std::string_view s) {
    for (const char c : s) {
      if (size_ == Capacity) break;
      chars_[size_++] = c;
    }
    return *this;
  }
  FixedText& add(char c) { return add(std::string_view(&c, 1)); }
  /// Decimal, with a leading '-' for negative values.
  FixedText& dec(std::int64_t v) {
    if (v < 0) {
      add('-');
      // Negate in unsigned arithmetic so that INT64_MIN is handled too.
      return udec(~static_cast<std::uint64_t>(v) + 1U);
    }
    return udec(static_cast<std::uint64_t>(v));
  }
  FixedText& udec(std::uint64_t v) {
    std::array<char, 20> digits{};
    std::size_t n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10U);
      v /= 10U;
    } while (v != 0 && n < digits.size());
    while (n > 0) add(digits[--n]);
    return *this;
  }
  /// "0x" and exactly `width` upper-case hex digits.
  FixedText& hex(std::uint64_t v, int width) {
    add("0x");
    return hex_digits(v, width);
  }
  /// Exactly `width` upper-case hex digits, no prefix.
  FixedText& hex_digits(std::uint64_t v, int width) {
    for (int i = width - 1; i >= 0; --i) {
      const auto nibble = static_cast<unsigned>((v >> (4 * i)) & 0xFU);
      add("0123456789ABCDEF"[nibble]);
    }
    return *this;
  }

 private:
  std::array<char, Capacity> chars_{};
  std::size_t size_ = 0;
};

}  // namespace sonoservo::fw
