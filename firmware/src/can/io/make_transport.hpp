// Builds the CanTransport a spec string names (can/transport_spec.hpp), optionally wrapped in
// the candump logger. Nothing is opened here: the caller calls open() at start-up.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "can/can_transport.hpp"
#include "can/transport_spec.hpp"

namespace sonoservo::can {

/// The transport for `spec` at `bitrate_bps` (nominal CAN bit rate). nullptr with `error` set
/// when the spec does not parse or the bit rate is one the transport cannot set (SLCAN: only
/// 10 k, 20 k, 50 k, 100 k, 125 k, 250 k, 500 k, 800 k, 1 M).
std::unique_ptr<CanTransport> make_transport(std::string_view spec, std::uint32_t bitrate_bps,
                                             std::string& error);
std::unique_ptr<CanTransport> make_transport(const TransportSpec& spec, std::uint32_t bitrate_bps,
                                             std::string& error);

/// Wraps `inner` so that every frame is logged to `log_path` in candump -l format, with
/// `interface` in each line (empty: the SocketCAN interface name for socketcan specs, else
/// "can0"). nullptr with `error` set when inner is null, the interface name is too long, or
/// the file cannot be created (it is created here, and truncated again at open()).
std::unique_ptr<CanTransport> with_candump_log(std::unique_ptr<CanTransport> inner,
                                               std::string log_path, std::string& error,
                                               std::string interface = "");

}  // namespace sonoservo::can
