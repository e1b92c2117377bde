#include "sim_drives/slcan_adapter.hpp"

#include <algorithm>
#include <cstring>

namespace sonoservo::host::sim_drives {
namespace {

constexpr char kBel[] = "\a";
constexpr char kHex[] = "0123456789ABCDEF";

bool is_hex(char c) {
  return (c >= '0' && c <= '9') || (c >= 'A' && c <= 'F') || (c >= 'a' && c <= 'f');
}

}  // namespace

std::uint64_t SplitMix64::next() {
  state_ += 0x9E37'79B9'7F4A'7C15ULL;
  std::uint64_t z = state_;
  z = (z ^ (z >> 30)) * 0xBF58'476D'1CE4'E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D0'49BB'1331'11EBULL;
  return z ^ (z >> 31);
}

double SplitMix64::uniform() {
  return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0);
}

SlcanAdapter::SlcanAdapter(std::uint64_t seed, std::size_t queue_lines)
    : rng_(seed), queue_(std::max<std::size_t>(queue_lines, 16)) {}

void SlcanAdapter::queue(const char* bytes, std::size_t len, std::int64_t now_ns) {
  if (count_ == queue_.size()) {
    ++counters_.queue_full;
    return;
  }
  Pending& p = queue_[(head_ + count_) % queue_.size()];
  p.due_ns = now_ns + faults_.delay_ns;
  p.len = static_cast<std::uint8_t>(std::min(len, p.bytes.size()));
  std::memcpy(p.bytes.data(), bytes, p.len);
  ++count_;
}

void SlcanAdapter::reply(const char* text, std::int64_t now_ns) {
  if (text[0] == '\a') ++counters_.refused;
  queue(text, std::strlen(text), now_ns);
}

void SlcanAdapter::on_host_bytes(std::span<const std::uint8_t> bytes, std::int64_t now_ns,
                                 FrameList& to_bus) {
  can::slcan::Line line;
  for (const std::uint8_t b : bytes) {
    if (decoder_.push(b, line)) on_line(line, to_bus, now_ns);
  }
}

void SlcanAdapter::on_line(const can::slcan::Line& line, FrameList& to_bus, std::int64_t now_ns) {
  using can::slcan::LineKind;
  switch (line.kind) {
    case LineKind::kFrame:
      if (!open_ || listen_only_) {
        reply(kBel, now_ns);
        return;
      }
      to_bus.push(line.frame);
      ++counters_.frames_to_bus;
      if (tx_ack_) reply(line.frame.extended ? "Z\r" : "z\r", now_ns);
      return;
    case LineKind::kCommand:
      ++counters_.commands;
      on_command(line, now_ns);
      return;
    case LineKind::kStatus:  // "Fxx" from the host: treated as the F command
      ++counters_.commands;
      reply("F00\r", now_ns);
      return;
    case LineKind::kOk:  // empty lines (hosts send a few to flush): ignored
    case LineKind::kError:
    case LineKind::kTxQueued:
      return;
  }
}

void SlcanAdapter::on_command(const can::slcan::Line& line, std::int64_t now_ns) {
  const char c = line.text_size > 0 ? line.text[0] : '\0';
  const std::size_t n = line.text_size;
  switch (c) {
    case 'S': {
      const auto rate = n == 2 ? can::slcan::bitrate_of_code(line.text[1]) : std::nullopt;
      if (open_ || !rate) {
        reply(kBel, now_ns);
        return;
      }
      bitrate_bps_ = *rate;
      reply("\r", now_ns);
      return;
    }
    case 'O':
    case 'L':
      if (open_ || n != 1) {
        reply(kBel, now_ns);
        return;
      }
      open_ = true;
      listen_only_ = c == 'L';
      reply("\r", now_ns);
      return;
    case 'C':
      open_ = false;
      listen_only_ = false;
      reply("\r", now_ns);
      return;
    case 'V':
      reply("V1013\r", now_ns);
      return;
    case 'N':
      reply("NSS01\r", now_ns);
      return;
    case 'F':
      reply("F00\r", now_ns);
      return;
    case 'Z':
      if (n == 2 && (line.text[1] == '0' || line.text[1] == '1')) {
        timestamps_ = line.text[1] == '1';
        reply("\r", now_ns);
      } else {
        reply(kBel, now_ns);
      }
      return;
    case 'M':  // acceptance code / mask: accepted, every frame passes
    case 'm':
      reply("\r", now_ns);
      return;
    default:  // 's' (custom bit timing) and anything else
      reply(kBel, now_ns);
      return;
  }
}

std::size_t SlcanAdapter::inject(std::array<char, 40>& line, std::size_t len) {
  // len includes the final '\r'; the frame text is line[0 … len-2].
  if (faults_.truncate_probability > 0.0 && len > 2 &&
      rng_.uniform() < faults_.truncate_probability) {
    const std::size_t cut = 1 + rng_.below(len - 2);  // keep 1 … len-2 characters
    line[cut] = '\r';
    ++counters_.truncated;
    return cut + 1;
  }
  if (faults_.corrupt_probability > 0.0 && rng_.uniform() < faults_.corrupt_probability) {
    ++counters_.corrupted;
    if (rng_.below(2) == 0) {
      // Flip one hex digit (identifier, length or data) to a different one.
      const std::size_t pos = 1 + rng_.below(len - 2);
      if (is_hex(line[pos])) {
        const char old = line[pos];
        char repl = old;
        while (repl == old) repl = kHex[rng_.below(16)];
        line[pos] = repl;
        return len;
      }
    }
    // Insert 1 … 3 garbage bytes (0x80 … 0xFF or printable) somewhere in the line.
    const std::size_t k = 1 + rng_.below(3);
    const std::size_t pos = rng_.below(len);
    const std::size_t room = std::min(k, line.size() - len);
    std::memmove(line.data() + pos + room, line.data() + pos, len - pos);
    for (std::size_t i = 0; i < room; ++i) {
      const std::uint64_t r = rng_.next();
      line[pos + i] = static_cast<char>((r & 1U) != 0 ? 0x80U + ((r >> 1) & 0x7FU)
                                                      : 0x21U + ((r >> 1) % 0x5EU));
    }
    return len + room;
  }
  return len;
}

void SlcanAdapter::on_bus_frame(const can::CanFrame& f, std::int64_t now_ns) {
  if (!open_) {
    ++counters_.frames_not_open;
    return;
  }
  std::array<char, 40> buf{};
  std::span<char, can::slcan::kMaxLine> line(buf.data(), can::slcan::kMaxLine);
  std::size_t len = 0;
  if (timestamps_) {
    const auto ms = static_cast<std::uint16_t>((now_ns / 1'000'000) % 60'000);
    len = can::slcan::encode_frame(f, ms, line);
  } else {
    len = can::slcan::encode_frame(f, line);
  }
  if (len == 0) return;
  len = inject(buf, len);
  ++counters_.frames_to_host;
  queue(buf.data(), len, now_ns);
}

std::size_t SlcanAdapter::take_due(std::int64_t now_ns, std::span<std::uint8_t> out) {
  std::size_t n = 0;
  while (count_ > 0) {
    const Pending& p = queue_[head_];
    if (p.due_ns > now_ns || n + p.len > out.size()) break;
    std::memcpy(out.data() + n, p.bytes.data(), p.len);
    n += p.len;
    head_ = (head_ + 1) % queue_.size();
    --count_;
  }
  return n;
}

bool SlcanAdapter::next_due(std::int64_t& due_ns) const {
  if (count_ == 0) return false;
  due_ns = queue_[head_].due_ns;
  return true;
}

}  // namespace sonoservo::host::sim_drives
