// "host:port" of a Modbus TCP endpoint (board `modbus.device`, `sim drives --listen`). Pure.
#pragma once

#include <cstdint>
#include <string_view>

namespace sonoservo::fw::modbus {

struct TcpEndpoint {
  std::string_view host;  ///< a view into the parsed text
  std::uint16_t port = 0;
};

/// Splits "host:port" at the last ':' ("[::1]:502" gives "::1"). False when the host is empty
/// or the port is not a number in 0..65535.
bool parse_tcp_endpoint(std::string_view text, TcpEndpoint& out);

}  // namespace sonoservo::fw::modbus
