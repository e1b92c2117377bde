// Private to sonoservo_modbus_io: the state of ModbusBus's I/O worker thread (the libmodbus
// link, per-joint enable state, counters shared with other threads as atomics).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "modbus/io/modbus_bus.hpp"
#include "modbus/io/modbus_link.hpp"
#include "modbus/round_stats.hpp"

namespace sonoservo::fw {

struct ModbusBus::Worker {
  explicit Worker(const ModbusConfig& cfg) : link(cfg) {}

  modbus::ModbusLink link;
  struct Joint {
    std::int32_t hold_counts = 0;  ///< target while enabling, before the first command
    bool holding = false;
    bool reset_last_round = false;   ///< fault reset was high in the last round
    std::uint32_t enable_count = 0;  ///< last enable() acted on
  };
  std::array<Joint, kMaxJoints> joint{};
  /// Rounds in which no joint answered (each a timeout); this many in a row → reconnect.
  static constexpr int kSilentRoundsBeforeReconnect = 3;
  int silent_rounds = 0;
  std::int64_t next_connect_ns = 0;  ///< earliest reconnection attempt (CLOCK_MONOTONIC)
  modbus::RoundStats stats;

  std::atomic<std::uint64_t> rounds{0};
  std::atomic<std::uint64_t> timeouts{0};
  std::atomic<std::uint64_t> exceptions{0};
  std::atomic<std::uint64_t> protocol_errors{0};
  std::atomic<std::uint64_t> disconnects{0};
  std::atomic<std::uint64_t> reconnects{0};
  std::atomic<std::uint64_t> reconnect_attempts{0};
  std::atomic<std::int64_t> round_p50_ns{0};
  std::atomic<std::int64_t> round_max_ns{0};
};

/// CLOCK_MONOTONIC [ns].
std::int64_t modbus_monotonic_ns();

}  // namespace sonoservo::fw
