#include "igtl/peer.hpp"

#include <sys/socket.h>

#include <algorithm>
#include <cerrno>

#include "igtl/tcp.hpp"
#include "sonoservo/protocol_io/errno_text.hpp"

namespace sonoservo::igtl {
namespace {

/// Bytes one read() takes from one peer before the others get their turn.
constexpr std::size_t kReadBudget = std::size_t{8} << 20;
constexpr std::size_t kSkipChunk = std::size_t{64} << 10;

struct CountType {
  Counters& c;
  void operator()(const ImageMsg&) const { ++c.images; }
  void operator()(const TransformMsg&) const { ++c.transforms; }
  void operator()(const PositionMsg&) const { ++c.positions; }
  void operator()(const PointMsg&) const { ++c.points; }
  void operator()(const StatusMsg&) const { ++c.statuses; }
  void operator()(const SensorMsg&) const { ++c.sensors; }
};

}  // namespace

Peer::Peer(int fd, const Limits& limits, std::int64_t now_ms)
    : fd_(fd), limits_(limits), last_rx_ms_(now_ms) {}

Peer::~Peer() {
  tcp::close_fd(fd_);
}

void Peer::count(Outcome o, const Message* m, Counters& c) const {
  switch (o) {
    case Outcome::kDecoded:
      if (m != nullptr) std::visit(CountType{c}, *m);
      break;
    case Outcome::kUnknown:
      ++c.unknown;
      break;
    case Outcome::kUnsupported:
      ++c.unsupported;
      break;
    case Outcome::kMalformed:
    case Outcome::kFatal:
      ++c.malformed;
      break;
  }
}

bool Peer::header_done(std::vector<Message>& out, Counters& c, std::string& why) {
  HeaderInfo info;
  const Outcome h = parse_header(header_, limits_.max_body_bytes, info, why);
  if (h != Outcome::kDecoded) {
    count(h, nullptr, c);
    return false;
  }
  got_ = 0;
  const Outcome o = incoming_.begin(header_, info, why);
  if (o == Outcome::kDecoded) {
    body_size_ = info.body_size;
    state_ = State::kBody;
    if (body_size_ == 0) body_done(out, c);
    return true;
  }
  count(o, nullptr, c);
  skip_left_ = info.body_size;
  state_ = skip_left_ == 0 ? State::kHeader : State::kSkip;
  return true;
}

void Peer::body_done(std::vector<Message>& out, Counters& c) {
  Message m;
  std::string why;
  const Outcome o = incoming_.finish(m, why);
  if (o == Outcome::kDecoded) {
    count(o, &m, c);
    out.push_back(std::move(m));
  } else {
    count(o, nullptr, c);
  }
  state_ = State::kHeader;
  got_ = 0;
}

bool Peer::read(std::vector<Message>& out, Counters& c, std::int64_t now_ms, std::string& why) {
  std::size_t budget = kReadBudget;
  std::array<std::byte, kSkipChunk> scratch;  // NOLINT(cppcoreguidelines-pro-type-member-init)
  while (budget > 0) {
    std::byte* dst = nullptr;
    std::size_t want = 0;
    switch (state_) {
      case State::kHeader:
        dst = header_.data() + got_;
        want = kHeaderBytes - got_;
        break;
      case State::kBody: {
        const std::span<std::byte> body = incoming_.body();
        dst = body.data() + got_;
        want = static_cast<std::size_t>(body_size_) - got_;
        break;
      }
      case State::kSkip:
        dst = scratch.data();
        want = static_cast<std::size_t>(std::min<std::uint64_t>(skip_left_, scratch.size()));
        break;
    }
    want = std::min(want, budget);
    const ssize_t n = ::recv(fd_, dst, want, MSG_DONTWAIT);
    if (n == 0) {
      why = (state_ == State::kHeader && got_ == 0) ? "peer closed the connection"
                                                    : "peer closed the connection mid-message";
      return false;
    }
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) return true;
      why = "recv: " + protocol_io::errno_text(errno);
      return false;
    }
    const auto got = static_cast<std::size_t>(n);
    budget -= got;
    c.bytes_received += got;
    last_rx_ms_ = now_ms;
    switch (state_) {
      case State::kHeader:
        got_ += got;
        if (got_ == kHeaderBytes && !header_done(out, c, why)) return false;
        break;
      case State::kBody:
        got_ += got;
        if (got_ == body_size_) body_done(out, c);
        break;
      case State::kSkip:
        skip_left_ -= got;
        if (skip_left_ == 0) {
          state_ = State::kHeader;
          got_ = 0;
        }
        break;
    }
  }
  return true;
}

bool Peer::stalled(std::int64_t now_ms) const {
  const bool mid = state_ != State::kHeader || got_ > 0;
  return mid && now_ms - last_rx_ms_ > limits_.stall_timeout_ms;
}

bool Peer::queue(const std::shared_ptr<const Packed>& p) {
  const std::size_t n = p->bytes().size();
  if (!tx_.empty() && tx_backlog_ + n > limits_.max_send_backlog_bytes) return false;
  tx_.push_back(p);
  tx_backlog_ += n;
  return true;
}

bool Peer::flush(Counters& c, std::string& why) {
  while (!tx_.empty()) {
    const std::span<const std::byte> b = tx_.front()->bytes();
    const ssize_t n =
        ::send(fd_, b.data() + tx_offset_, b.size() - tx_offset_, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) return true;
      why = "send: " + protocol_io::errno_text(errno);
      return false;
    }
    const auto sent = static_cast<std::size_t>(n);
    c.bytes_sent += sent;
    tx_offset_ += sent;
    tx_backlog_ -= sent;
    if (tx_offset_ == b.size()) {
      tx_.pop_front();
      tx_offset_ = 0;
    }
  }
  return true;
}

}  // namespace sonoservo::igtl
