// Host side of the controller link (OS shell): UDP socket to one controller plus the protocol
// endpoint in the host role. Datagrams from any other address are dropped and counted.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "sonoservo/protocol/endpoint.hpp"
#include "sonoservo/protocol_io/udp.hpp"

namespace sonoservo::host {

class HostLink {
 public:
  HostLink(const protocol::Key& key, const protocol::EndpointConfig& cfg,
           protocol::RandomSource rng = {});
  /// Opens a socket on an ephemeral local port that talks to `controller`.
  bool open(const protocol_io::Address& controller, std::string& error);
  /// Sends the HELLO or HEARTBEAT that is due, if any.
  void tick(std::int64_t now_ns);
  /// Sends an application message in the open session.
  protocol::SendResult send(const protocol::Message& m, std::int64_t now_ns);
  /// Takes one datagram if one is waiting: returns false when none. `r` holds the verdict.
  bool receive_one(std::int64_t now_ns, protocol::RxResult& r);
  /// Waits up to timeout_ms for a datagram.
  bool wait(int timeout_ms) const { return sock_.wait_readable(timeout_ms); }

  [[nodiscard]] protocol::Endpoint& endpoint() { return ep_; }
  [[nodiscard]] const protocol::Endpoint& endpoint() const { return ep_; }
  [[nodiscard]] std::uint64_t foreign_datagrams() const { return foreign_; }
  [[nodiscard]] std::uint64_t send_failures() const { return send_failures_; }

 private:
  void transmit(std::size_t n);
  protocol::Endpoint ep_;
  protocol_io::UdpSocket sock_;
  protocol_io::Address controller_;
  std::array<std::uint8_t, protocol::kMaxFrame + 1> rx_{};
  std::array<std::uint8_t, protocol::kMaxFrame> tx_{};
  std::array<std::uint8_t, protocol::kMaxFrame> scratch_{};
  std::uint64_t foreign_ = 0;
  std::uint64_t send_failures_ = 0;
};

}  // namespace sonoservo::host
