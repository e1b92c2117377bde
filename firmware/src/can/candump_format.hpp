// One frame as a line of a candump log (`candump -l`, read by canplayer and log2asc):
//   (1700000000.123456) can0 123#DEADBEEF
// Timestamp [s.µs, CLOCK_REALTIME], interface name, identifier in hex (3 digits standard, 8
// extended, 8 with CAN_ERR_FLAG 0x20000000 for error frames), '#', data in hex; remote frames
// "123#R" or "123#R5" (with their length). Pure: fixed buffers, no allocation, no OS headers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "can/can_frame.hpp"

namespace sonoservo::can::candump {

/// Longest interface name (Linux IFNAMSIZ − 1) [characters].
inline constexpr std::size_t kMaxInterface = 15;
/// Longest line format() writes, including the '\n' (no NUL is written) [characters].
inline constexpr std::size_t kMaxLine = 1 + 20 + 1 + 6 + 1 + 1 + kMaxInterface + 1 + 8 + 1 + 16 + 1;

/// A parsed log line.
struct Record {
  std::int64_t time_ns = 0;  ///< since the Unix epoch [ns] (microsecond resolution in the log)
  std::array<char, kMaxInterface + 1> interface {};  ///< NUL-terminated
  CanFrame frame;
};

/// Writes one line ending in '\n' into `out`; returns its length, 0 when the frame is not
/// valid, the name is empty or longer than kMaxInterface, or time_ns is negative.
std::size_t format(std::int64_t time_ns, std::string_view interface, const CanFrame& f,
                   std::span<char, kMaxLine> out);

/// Why parse() refused a line.
enum class ParseError : std::uint8_t {
  kNone,
  kTimestamp,  ///< missing or bad "(seconds.micros)"
  kInterface,  ///< missing, empty or too long interface name
  kId,         ///< bad identifier (not 3 or 8 hex digits, out of range)
  kSeparator,  ///< no '#' after the identifier, or "##" (CAN FD, not supported)
  kData,       ///< odd or non-hex data digits, more than 8 bytes, bad remote length
};
[[nodiscard]] const char* parse_error_text(ParseError e);

/// Parses one line (a trailing '\n' or "\r\n" is allowed; '.' separators between data bytes
/// are accepted as canplayer does). kNone when `out` holds the record.
ParseError parse(std::string_view line, Record& out);

}  // namespace sonoservo::can::candump
