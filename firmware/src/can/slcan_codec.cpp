#include "can/slcan_codec.hpp"

#include <algorithm>

namespace sonoservo::can::slcan {
namespace {

constexpr char kCr = '\r';
constexpr char kBel = '\x07';
constexpr char kLf = '\n';
constexpr std::array<char, 16> kHexDigits = {'0', '1', '2', '3', '4', '5', '6', '7',
                                             '8', '9', 'A', 'B', 'C', 'D', 'E', 'F'};
/// Standard SLCAN rates [bit/s], indexed by the 'S' digit.
constexpr std::array<std::uint32_t, 9> kRates = {10'000,  20'000,  50'000,  100'000,  125'000,
                                                 250'000, 500'000, 800'000, 1'000'000};

/// Value of one hex digit (either case), −1 when it is none.
int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/// Parses `n` hex digits at line[pos]; false when any is not hex.
bool parse_hex(std::span<const char> line, std::size_t pos, std::size_t n, std::uint32_t& value) {
  if (pos + n > line.size()) return false;
  value = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int v = hex_value(line[pos + i]);
    if (v < 0) return false;
    value = (value << 4U) | static_cast<std::uint32_t>(v);
  }
  return true;
}

void put_hex(std::uint32_t value, std::size_t digits, char* out) {
  for (std::size_t i = 0; i < digits; ++i) {
    out[digits - 1 - i] = kHexDigits[value & 0xFU];
    value >>= 4U;
  }
}

bool printable(char c) {
  return c >= 0x20 && c <= 0x7E;
}

bool is_letter(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}

/// 't', 'T', 'r', 'R' lines: id, length, data (not for remote frames), optional timestamp.
bool decode_frame(std::span<const char> line, Line& out) {
  const char kind = line[0];
  const bool extended = kind == 'T' || kind == 'R';
  const bool rtr = kind == 'r' || kind == 'R';
  const std::size_t id_digits = extended ? 8 : 3;
  std::uint32_t id = 0;
  if (!parse_hex(line, 1, id_digits, id)) return false;
  if (id > (extended ? kMaxExtendedId : kMaxStandardId)) return false;
  const std::size_t len_pos = 1 + id_digits;
  if (len_pos >= line.size()) return false;
  const char len_char = line[len_pos];
  if (len_char < '0' || len_char > '8') return false;
  const auto len = static_cast<std::uint8_t>(len_char - '0');
  const std::size_t data_pos = len_pos + 1;
  const std::size_t data_digits = rtr ? 0 : 2U * len;
  const std::size_t rest = line.size() - data_pos;
  if (rest != data_digits && rest != data_digits + 4) return false;
  CanFrame f;
  f.id = id;
  f.len = len;
  f.extended = extended;
  f.rtr = rtr;
  for (std::size_t i = 0; i < data_digits / 2; ++i) {
    std::uint32_t byte = 0;
    if (!parse_hex(line, data_pos + 2 * i, 2, byte)) return false;
    f.data[i] = static_cast<std::uint8_t>(byte);
  }
  bool has_timestamp = false;
  std::uint32_t timestamp = 0;
  if (rest == data_digits + 4) {
    if (!parse_hex(line, data_pos + data_digits, 4, timestamp)) return false;
    has_timestamp = true;
  }
  out.kind = LineKind::kFrame;
  out.frame = f;
  out.has_timestamp = has_timestamp;
  out.timestamp_ms = static_cast<std::uint16_t>(timestamp);
  return true;
}

}  // namespace

std::optional<char> bitrate_code(std::uint32_t bitrate_bps) {
  for (std::size_t i = 0; i < kRates.size(); ++i) {
    if (kRates[i] == bitrate_bps) return static_cast<char>('0' + static_cast<int>(i));
  }
  return std::nullopt;
}

std::optional<std::uint32_t> bitrate_of_code(char code) {
  if (code < '0' || code > '8') return std::nullopt;
  return kRates[static_cast<std::size_t>(code - '0')];
}

namespace {

/// Encodes the frame without its '\r'; returns the length, 0 when not encodable.
std::size_t encode_body(const CanFrame& f, std::span<char, kMaxLine> out) {
  if (!valid(f) || f.error) return 0;
  std::size_t n = 0;
  if (f.rtr) {
    out[n++] = f.extended ? 'R' : 'r';
  } else {
    out[n++] = f.extended ? 'T' : 't';
  }
  const std::size_t id_digits = f.extended ? 8 : 3;
  put_hex(f.id, id_digits, &out[n]);
  n += id_digits;
  out[n++] = static_cast<char>('0' + f.len);
  if (!f.rtr) {
    for (std::size_t i = 0; i < f.len; ++i) {
      put_hex(f.data[i], 2, &out[n]);
      n += 2;
    }
  }
  return n;
}

}  // namespace

std::size_t encode_frame(const CanFrame& f, std::span<char, kMaxLine> out) {
  std::size_t n = encode_body(f, out);
  if (n == 0) return 0;
  out[n++] = kCr;
  return n;
}

std::size_t encode_frame(const CanFrame& f, std::uint16_t timestamp_ms,
                         std::span<char, kMaxLine> out) {
  std::size_t n = encode_body(f, out);
  if (n == 0) return 0;
  put_hex(timestamp_ms % 60000U, 4, &out[n]);
  n += 4;
  out[n++] = kCr;
  return n;
}

bool decode_line(std::span<const char> line, Line& out) {
  out = Line{};
  if (line.empty()) {
    out.kind = LineKind::kOk;
    return true;
  }
  if (line.size() == 1 && line[0] == kBel) {
    out.kind = LineKind::kError;
    return true;
  }
  if (line.size() >= kMaxLine) return false;
  if (!std::all_of(line.begin(), line.end(), printable)) return false;
  const char first = line[0];
  switch (first) {
    case 't':
    case 'T':
    case 'r':
    case 'R':
      return decode_frame(line, out);
    case 'z':
    case 'Z':
      if (line.size() == 1) {
        out.kind = LineKind::kTxQueued;
        return true;
      }
      break;
    case 'F':
      if (line.size() == 3) {
        std::uint32_t flags = 0;
        if (!parse_hex(line, 1, 2, flags)) return false;
        out.kind = LineKind::kStatus;
        out.status = static_cast<std::uint8_t>(flags);
        return true;
      }
      break;
    default:
      if (!is_letter(first)) return false;
      break;
  }
  out.kind = LineKind::kCommand;
  std::copy(line.begin(), line.end(), out.text.begin());
  out.text_size = line.size();
  return true;
}

bool Decoder::finish(Line& out) {
  const bool was_overlong = overlong_;
  const std::size_t size = size_;
  reset();
  if (was_overlong) {
    ++counters_.overlong;
    return false;
  }
  if (!decode_line(std::span<const char>(buf_.data(), size), out)) {
    ++counters_.malformed;
    return false;
  }
  ++counters_.lines;
  return true;
}

bool Decoder::push(std::uint8_t byte, Line& out) {
  const auto c = static_cast<char>(byte);
  if (c == kCr) return finish(out);
  if (c == kBel) {
    // A refusal is a line by itself; whatever came before it was cut short.
    if (overlong_) {
      ++counters_.overlong;
    } else if (size_ > 0) {
      ++counters_.malformed;
    }
    reset();
    out = Line{};
    out.kind = LineKind::kError;
    ++counters_.lines;
    return true;
  }
  if (size_ == 0 && !overlong_) {
    if (c == kLf) return false;  // "\r\n" line ends: the '\n' is ignored
    if (!printable(c)) {
      ++counters_.noise;
      return false;
    }
  } else if (!printable(c)) {
    ++counters_.noise;  // kept in the line, which then fails to decode
  }
  if (overlong_) return false;
  if (size_ + 1 >= kMaxLine) {  // no room left for a valid line's content
    overlong_ = true;
    return false;
  }
  buf_[size_++] = c;
  return false;
}

}  // namespace sonoservo::can::slcan
