// Controller side of the host link (OS shell): a non-blocking UDP socket and the protocol
// endpoint. Each control cycle drains at most a fixed number of datagrams, so a flood costs a
// bounded time per cycle. The reply address is learned only from authenticated frames of the
// open session, so nobody without the key can redirect the controller's traffic.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "sonoservo/protocol/endpoint.hpp"
#include "sonoservo/protocol_io/udp.hpp"

namespace sonoservo::fw {

/// What arrived during one cycle. Fixed capacity; extra commands are counted, not queued.
struct Inbox {
  static constexpr std::size_t kMaxCommands = 8;
  bool session_opened = false;
  bool has_goal = false;
  protocol::Goal goal;  ///< the newest GOAL of the cycle (older ones of the same cycle dropped)
  std::uint32_t goal_seq = 0;
  std::size_t n_commands = 0;
  std::array<protocol::Command, kMaxCommands> commands{};
  std::array<std::uint32_t, kMaxCommands> command_seq{};
  std::uint64_t commands_dropped = 0;
  std::uint64_t goals_superseded = 0;
  void clear() {
    session_opened = has_goal = false;
    n_commands = 0;
  }
};

class ControllerLink {
 public:
  ControllerLink(const protocol::Key& key, const protocol::EndpointConfig& cfg,
                 protocol::RandomSource rng = {});
  /// Binds the socket. Returns false with `error` set.
  bool open(const protocol_io::Address& listen, std::string& error);
  /// Drains up to `max_frames` datagrams into `in` (does not clear it). Returns the number read.
  std::size_t receive(std::int64_t now_ns, Inbox& in, std::size_t max_frames);
  /// Processes one datagram as if received from `from` (receive() calls this for each one).
  void process(std::span<const std::uint8_t> datagram, const protocol_io::Address& from,
               std::int64_t now_ns, Inbox& in);
  /// Sends a message to the host of the open session. False if none or the send failed.
  bool send(const protocol::Message& m, std::int64_t now_ns);
  /// Sends due heartbeats.
  void tick(std::int64_t now_ns);

  [[nodiscard]] protocol::Endpoint& endpoint() { return ep_; }
  [[nodiscard]] std::uint16_t local_port() const { return sock_.local_port(); }
  [[nodiscard]] std::uint64_t send_failures() const { return send_failures_; }
  [[nodiscard]] std::uint64_t oversize_datagrams() const { return oversize_; }

 private:
  void transmit(std::span<const std::uint8_t> bytes, const protocol_io::Address& to);
  protocol::Endpoint ep_;
  protocol_io::UdpSocket sock_;
  protocol_io::Address peer_;
  std::array<std::uint8_t, protocol::kMaxFrame + 1> rx_{};
  std::array<std::uint8_t, protocol::kMaxFrame> tx_{};
  std::array<std::uint8_t, protocol::kMaxFrame> reply_{};
  std::uint64_t send_failures_ = 0;
  std::uint64_t oversize_ = 0;
};

}  // namespace sonoservo::fw
