#include "modbus/modbus_endpoint.hpp"

#include <charconv>

namespace sonoservo::fw::modbus {

bool parse_tcp_endpoint(std::string_view text, TcpEndpoint& out) {
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 >= text.size()) return false;
  std::string_view host = text.substr(0, colon);
  const std::string_view port = text.substr(colon + 1);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  if (host.empty()) return false;
  unsigned value = 0;
  const auto r = std::from_chars(port.data(), port.data() + port.size(), value);
  if (r.ec != std::errc{} || r.ptr != port.data() + port.size() || value > 65535U) return false;
  out.host = host;
  out.port = static_cast<std::uint16_t>(value);
  return true;
}

}  // namespace sonoservo::fw::modbus
