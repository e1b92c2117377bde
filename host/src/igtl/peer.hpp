// One OpenIGTLink TCP connection: reads whatever the socket holds without blocking, assembles
// messages across reads (a slow peer stalls nobody), decodes them with the codec, and writes a
// bounded backlog of packed messages. Shared by Server and Client.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "igtl/codec.hpp"
#include "igtl/messages.hpp"

namespace sonoservo::igtl {

class Peer {
 public:
  /// Takes ownership of a connected non-blocking `fd`.
  Peer(int fd, const Limits& limits, std::int64_t now_ms);
  ~Peer();
  Peer(const Peer&) = delete;
  Peer& operator=(const Peer&) = delete;

  int fd() const { return fd_; }

  /// Reads what the socket holds now (at most a fairness budget) and appends every complete
  /// message to `out`, counting each in `c`. False when the peer must be dropped (closed, error,
  /// bad header, body over the limit), with `why`.
  bool read(std::vector<Message>& out, Counters& c, std::int64_t now_ms, std::string& why);

  /// True when part of a message has arrived and nothing more for longer than the stall limit.
  bool stalled(std::int64_t now_ms) const;

  /// Queues a packed message unless the unsent backlog is over the limit (then false).
  bool queue(const std::shared_ptr<const Packed>& p);
  /// Writes what the socket takes now. False on a send error, with `why`.
  bool flush(Counters& c, std::string& why);
  bool wants_write() const { return !tx_.empty(); }

 private:
  enum class State : std::uint8_t { kHeader, kBody, kSkip };
  void count(Outcome o, const Message* m, Counters& c) const;
  bool header_done(std::vector<Message>& out, Counters& c, std::string& why);
  void body_done(std::vector<Message>& out, Counters& c);

  int fd_ = -1;
  Limits limits_;
  State state_ = State::kHeader;
  std::array<std::byte, kHeaderBytes> header_{};
  std::size_t got_ = 0;          // bytes of the current header or body so far
  std::uint64_t skip_left_ = 0;  // kSkip: body bytes still to discard
  std::uint64_t body_size_ = 0;  // kBody
  Incoming incoming_;
  std::int64_t last_rx_ms_ = 0;
  std::deque<std::shared_ptr<const Packed>> tx_;
  std::size_t tx_offset_ = 0;  // bytes of tx_.front() already sent
  std::size_t tx_backlog_ = 0;
};

}  // namespace sonoservo::igtl
