// libFuzzer target: the SLCAN line decoder (and candump line parser) on arbitrary bytes. Checks
// that the decoder never returns a malformed line: every frame is valid() and re-encodes to a
// line that decodes to the same frame; command text stays within kMaxLine; the counters only
// grow. Seeds: tests/fuzz/corpus/fuzz_slcan/.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "can/candump_format.hpp"
#include "can/slcan_codec.hpp"

namespace {

using sonoservo::can::CanFrame;
namespace slcan = sonoservo::can::slcan;
namespace candump = sonoservo::can::candump;

void check(bool ok) {
  if (!ok) std::abort();
}

void check_line(const slcan::Line& line) {
  check(line.text_size < slcan::kMaxLine);
  if (line.kind != slcan::LineKind::kFrame) return;
  const CanFrame& f = line.frame;
  check(sonoservo::can::valid(f) && !f.error);
  std::array<char, slcan::kMaxLine> buf{};
  const std::size_t n = line.has_timestamp ? slcan::encode_frame(f, line.timestamp_ms, buf)
                                           : slcan::encode_frame(f, buf);
  check(n > 1 && buf[n - 1] == '\r');
  slcan::Line again;
  check(slcan::decode_line(std::span<const char>(buf.data(), n - 1), again));
  check(again.kind == slcan::LineKind::kFrame && again.frame == f);
  // Timestamps are re-encoded modulo 60000 ms.
  check(again.has_timestamp == line.has_timestamp);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  slcan::Decoder decoder;
  std::uint64_t last_total = 0;
  for (std::size_t i = 0; i < size; ++i) {
    slcan::Line line;
    if (decoder.push(data[i], line)) check_line(line);
    const auto& c = decoder.counters();
    const std::uint64_t total = c.lines + c.malformed + c.overlong + c.noise;
    check(total >= last_total);
    last_total = total;
  }
  // The whole input as one line (without its '\r').
  slcan::Line line;
  if (slcan::decode_line(std::span<const char>(reinterpret_cast<const char*>(data), size), line)) {
    check_line(line);
  }
  // The same bytes as a candump log line: a parsed record formats back to a parseable line.
  candump::Record rec;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  if (candump::parse(text, rec) == candump::ParseError::kNone) {
    std::array<char, candump::kMaxLine> out{};
    const std::size_t n = candump::format(rec.time_ns, rec.interface.data(), rec.frame, out);
    if (n > 0) {
      candump::Record back;
      check(candump::parse(std::string_view(out.data(), n), back) == candump::ParseError::kNone);
      check(back.frame == rec.frame);
    }
  }
  return 0;
}
