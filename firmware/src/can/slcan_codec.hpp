// SLCAN (the Lawicel ASCII protocol that CANable, USBtin and similar USB-CAN adapters speak on a
// serial port): encoding of frames and commands, and an incremental decoder that turns a byte
// stream into lines. Pure: no OS headers, no allocation; the tty is the transport's business.
//
// Lines end in '\r' (0x0D). Frames: 't' iii l d… (standard), 'T' iiiiiiii l d… (extended),
// 'r' iii l / 'R' iiiiiiii l (remote), l = data length 0 … 8, d = two hex digits per byte; an
// optional 4-hex-digit timestamp [ms] follows the data when the adapter has timestamps on.
// Replies: "\r" (ok), BEL 0x07 (error), "z\r" / "Z\r" (frame queued, on adapters that say so).
// Commands: "S0" … "S8" (10 k … 1 Mbit/s), "O" (open), "C" (close), "F" (status flags), "V"
// (version), "N" (serial number), "Z0"/"Z1" (timestamps off/on).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "can/can_frame.hpp"

namespace sonoservo::can::slcan {

/// Longest valid line including the '\r': 'T' + 8 id + 1 len + 16 data + 4 timestamp + CR.
inline constexpr std::size_t kMaxLine = 31;

/// The 'S' digit for a standard bit rate [bit/s] (10 k, 20 k, 50 k, 100 k, 125 k, 250 k,
/// 500 k, 800 k, 1 M); nullopt for any other rate.
[[nodiscard]] std::optional<char> bitrate_code(std::uint32_t bitrate_bps);
/// The bit rate [bit/s] of an 'S' digit; nullopt when it is not '0' … '8'.
[[nodiscard]] std::optional<std::uint32_t> bitrate_of_code(char code);

/// Writes `f` as one line ending in '\r' into `out`; returns its length, 0 when !valid(f) or f
/// is an error frame (SLCAN cannot send one).
std::size_t encode_frame(const CanFrame& f, std::span<char, kMaxLine> out);
/// Same with a trailing timestamp [ms, modulo 60000] (adapter side, Z1 mode).
std::size_t encode_frame(const CanFrame& f, std::uint16_t timestamp_ms,
                         std::span<char, kMaxLine> out);

/// What one complete line was.
enum class LineKind : std::uint8_t {
  kFrame,     ///< a CAN frame (frame, has_timestamp, timestamp_ms set)
  kOk,        ///< an empty line: the adapter's "ok"
  kError,     ///< BEL: the adapter refused the last command
  kTxQueued,  ///< "z" / "Z": the adapter queued the frame we sent
  kCommand,   ///< any other line starting with a letter (text holds it without the '\r')
  kStatus,    ///< "Fxx": the status flags byte in `status`
};

struct Line {
  LineKind kind = LineKind::kOk;
  CanFrame frame;
  bool has_timestamp = false;
  std::uint16_t timestamp_ms = 0;
  std::uint8_t status =
      0;  ///< kStatus: bit 2 error warning, 5 error passive, 7 bus error (Lawicel)
  std::array<char, kMaxLine> text{};  ///< kCommand: the line, without '\r'
  std::size_t text_size = 0;
};

struct DecoderCounters {
  std::uint64_t lines = 0;      ///< complete lines decoded (every kind)
  std::uint64_t malformed = 0;  ///< lines that did not decode (bad hex, bad length, …): dropped
  std::uint64_t overlong = 0;   ///< lines longer than kMaxLine: dropped up to the next '\r'
  std::uint64_t noise = 0;      ///< bytes outside any line (control characters, 0x80 … 0xFF)
};

/// Incremental decoder: push bytes one at a time; a complete line is returned through `out`.
/// Malformed and overlong lines are counted and dropped, never returned; a BEL is a line by
/// itself. State survives arbitrary byte streams (fuzzed: tests/fuzz/fuzz_slcan.cpp).
class Decoder {
 public:
  /// Feeds one byte. True when it completed a line, which is then in `out`.
  bool push(std::uint8_t byte, Line& out);
  /// Forgets a partial line (after reopening the port).
  void reset() {
    size_ = 0;
    overlong_ = false;
  }
  [[nodiscard]] const DecoderCounters& counters() const { return counters_; }

 private:
  bool finish(Line& out);
  std::array<char, kMaxLine> buf_{};
  std::size_t size_ = 0;
  bool overlong_ = false;
  DecoderCounters counters_;
};

/// Decodes one complete line (without its '\r'). False when malformed.
bool decode_line(std::span<const char> line, Line& out);

}  // namespace sonoservo::can::slcan
