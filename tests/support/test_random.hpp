// Deterministic randomness for tests: a seeded generator usable as the protocol's nonce source.
#pragma once

#include <cstdint>
#include <random>
#include <span>

#include "sonoservo/protocol/endpoint.hpp"

namespace sonoservo::test {

/// Counter-based byte source: byte i of the stream is a fixed function of (seed, i).
class DeterministicBytes {
 public:
  explicit DeterministicBytes(std::uint64_t seed) : seed_(seed) {}
  void fill(std::span<std::uint8_t> out);
  /// A RandomSource that draws from this object (which must outlive the endpoint).
  protocol::RandomSource source();

 private:
  std::uint64_t seed_;
  std::uint64_t counter_ = 0;
};

/// Test pair of endpoints with the handshake done, and helpers to pass frames between them.
struct LinkPair {
  explicit LinkPair(const protocol::Key& key, std::uint64_t seed = 1,
                    const protocol::EndpointConfig& cfg = {});
  /// Host polls (HELLO), controller answers (WELCOME), host polls (HEARTBEAT) → controller.
  /// Returns true when both ends consider the session open.
  bool handshake(std::int64_t now_ns);
  DeterministicBytes host_rng;
  DeterministicBytes ctl_rng;
  protocol::Endpoint host;
  protocol::Endpoint ctl;
};

/// A fixed test key (bytes 0x00..0x1f).
protocol::Key test_key();

}  // namespace sonoservo::test
