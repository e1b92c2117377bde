#include "can/candump_format.hpp"

#include <algorithm>

namespace sonoservo::can::candump {
namespace {

constexpr std::array<char, 16> kHex = {'0', '1', '2', '3', '4', '5', '6', '7',
                                       '8', '9', 'A', 'B', 'C', 'D', 'E', 'F'};
constexpr std::uint32_t kErrFlag = 0x2000'0000;
constexpr std::uint32_t kIdMask = 0x1FFF'FFFF;

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/// Writes `value` in `digits` hex digits at out[n]; returns the new length.
std::size_t put_hex(std::uint32_t value, std::size_t digits, std::span<char> out, std::size_t n) {
  for (std::size_t i = 0; i < digits; ++i) {
    out[n + digits - 1 - i] = kHex[value & 0xFU];
    value >>= 4U;
  }
  return n + digits;
}

/// Writes `value` in decimal, zero-padded to at least `width` digits; returns the new length.
std::size_t put_decimal(std::uint64_t value, std::size_t width, std::span<char> out,
                        std::size_t n) {
  std::array<char, 20> digits{};
  std::size_t count = 0;
  do {
    digits[count++] = static_cast<char>('0' + static_cast<int>(value % 10));
    value /= 10;
  } while (value != 0);
  while (count < width && count < digits.size()) digits[count++] = '0';
  for (std::size_t i = 0; i < count; ++i) out[n++] = digits[count - 1 - i];
  return n;
}

bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

}  // namespace

std::size_t format(std::int64_t time_ns, std::string_view interface, const CanFrame& f,
                   std::span<char, kMaxLine> out) {
  if (time_ns < 0 || interface.empty() || interface.size() > kMaxInterface) return 0;
  if (f.len > 8 || (!f.error && !valid(f))) return 0;
  const auto t = static_cast<std::uint64_t>(time_ns);
  std::size_t n = 0;
  out[n++] = '(';
  n = put_decimal(t / 1'000'000'000U, 10, out, n);
  out[n++] = '.';
  n = put_decimal((t % 1'000'000'000U) / 1000U, 6, out, n);
  out[n++] = ')';
  out[n++] = ' ';
  for (char c : interface) out[n++] = c;
  out[n++] = ' ';
  if (f.error) {
    n = put_hex(kErrFlag | (f.id & kIdMask), 8, out, n);
  } else {
    n = put_hex(f.id, f.extended ? 8 : 3, out, n);
  }
  out[n++] = '#';
  if (f.rtr && !f.error) {
    out[n++] = 'R';
    if (f.len > 0) out[n++] = kHex[f.len];
  } else {
    for (std::size_t i = 0; i < f.len; ++i) n = put_hex(f.data[i], 2, out, n);
  }
  out[n++] = '\n';
  return n;
}

const char* parse_error_text(ParseError e) {
  switch (e) {
    case ParseError::kNone:
      return "ok";
    case ParseError::kTimestamp:
      return "bad timestamp (expected \"(seconds.microseconds)\")";
    case ParseError::kInterface:
      return "bad interface name";
    case ParseError::kId:
      return "bad identifier (3 or 8 hex digits)";
    case ParseError::kSeparator:
      return "no '#' after the identifier (CAN FD \"##\" is not supported)";
    case ParseError::kData:
      return "bad data (hex byte pairs, at most 8 bytes; remote: R or R0..R8)";
  }
  return "?";
}

ParseError parse(std::string_view line, Record& out) {
  out = Record{};
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  // "(seconds.micros)"
  if (line.empty() || line[0] != '(') return ParseError::kTimestamp;
  std::size_t i = 1;
  std::uint64_t seconds = 0;
  std::size_t digits = 0;
  while (i < line.size() && is_digit(line[i]) && digits < 12) {
    seconds = seconds * 10 + static_cast<std::uint64_t>(line[i] - '0');
    ++i;
    ++digits;
  }
  // Seconds must keep time_ns within int64 (until the year 2262).
  constexpr std::uint64_t kMaxSeconds = 9'223'372'035;
  if (digits == 0 || seconds > kMaxSeconds || i >= line.size() || line[i] != '.') {
    return ParseError::kTimestamp;
  }
  ++i;
  std::uint64_t micros = 0;
  digits = 0;
  while (i < line.size() && is_digit(line[i])) {
    if (digits == 6) return ParseError::kTimestamp;
    micros = micros * 10 + static_cast<std::uint64_t>(line[i] - '0');
    ++i;
    ++digits;
  }
  if (digits != 6 || i >= line.size() || line[i] != ')') return ParseError::kTimestamp;
  ++i;
  out.time_ns = static_cast<std::int64_t>(seconds * 1'000'000'000U + micros * 1000U);
  // " interface "
  if (i >= line.size() || line[i] != ' ') return ParseError::kInterface;
  ++i;
  const std::size_t name_start = i;
  while (i < line.size() && line[i] != ' ') ++i;
  const std::size_t name_len = i - name_start;
  if (name_len == 0 || name_len > kMaxInterface || i >= line.size()) return ParseError::kInterface;
  std::copy_n(line.begin() + static_cast<std::ptrdiff_t>(name_start), name_len,
              out.interface.begin());
  ++i;
  // identifier
  const std::size_t id_start = i;
  std::uint32_t id = 0;
  while (i < line.size() && hex_value(line[i]) >= 0) {
    if (i - id_start == 8) return ParseError::kId;
    id = (id << 4U) | static_cast<std::uint32_t>(hex_value(line[i]));
    ++i;
  }
  const std::size_t id_digits = i - id_start;
  CanFrame& f = out.frame;
  if (id_digits == 3) {
    f.id = id;
  } else if (id_digits == 8) {
    if ((id & kErrFlag) != 0) {
      f.error = true;
      f.id = id & kIdMask;
    } else if (id > kMaxExtendedId) {
      return ParseError::kId;
    } else {
      f.id = id;
      f.extended = true;
    }
  } else {
    return ParseError::kId;
  }
  if (i >= line.size() || line[i] != '#') return ParseError::kSeparator;
  ++i;
  if (i < line.size() && line[i] == '#') return ParseError::kSeparator;
  // data or remote request
  if (i < line.size() && (line[i] == 'R' || line[i] == 'r') && !f.error) {
    f.rtr = true;
    ++i;
    if (i < line.size()) {
      if (line.size() - i != 1 || line[i] < '0' || line[i] > '8') return ParseError::kData;
      f.len = static_cast<std::uint8_t>(line[i] - '0');
    }
    return ParseError::kNone;
  }
  while (i < line.size()) {
    if (line[i] == '.') {
      ++i;
      continue;
    }
    if (i + 1 >= line.size() || f.len == 8) return ParseError::kData;
    const int hi = hex_value(line[i]);
    const int lo = hex_value(line[i + 1]);
    if (hi < 0 || lo < 0) return ParseError::kData;
    f.data[f.len++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  return ParseError::kNone;
}

}  // namespace sonoservo::can::candump
