// Golden test vectors of protocol v1 (tests/vectors/protocol_v1.txt): a fixed conversation
// between a host and a controller with key 00 01 … 1f and deterministic nonces. Firmware-side
// and host-side tests replay it and compare every byte.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sonoservo/protocol/endpoint.hpp"
#include "sonoservo/protocol/messages.hpp"

namespace sonoservo::test {

struct GoldenFrame {
  std::string name;
  std::string dir;  ///< "h2c" or "c2h"
  std::int64_t time_ns = 0;
  std::vector<std::uint8_t> bytes;
};

/// Reads the vector file; fails the calling test (via the returned empty list and `error`).
std::vector<GoldenFrame> load_golden(const std::string& path, std::string& error);
std::string golden_path();

/// The application messages of the conversation, in order, with the values the vectors carry.
protocol::Command golden_startup();
protocol::Goal golden_goal_with_orientation();
protocol::Goal golden_goal_target_lost();
protocol::Ack golden_ack();
protocol::State golden_state();
protocol::FaultEvent golden_fault();
/// Payload of a GOAL whose x coordinate is NaN (sent with send_raw to draw a NACK).
std::vector<std::uint8_t> golden_nan_goal_payload();

/// Runs the conversation on two fresh endpoints (host seed 1, controller seed 1001) and returns
/// every frame in order. Both sides may be supplied by the caller (e.g. the firmware's and the
/// host's factories); they must be fresh and built with DeterministicBytes(1) / (1001).
std::vector<GoldenFrame> run_golden_conversation(protocol::Endpoint& host, protocol::Endpoint& ctl);

std::string to_hex(const std::vector<std::uint8_t>& b);
std::vector<std::uint8_t> from_hex(const std::string& s, bool& ok);

}  // namespace sonoservo::test
