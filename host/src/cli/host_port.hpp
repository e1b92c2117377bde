// "HOST:PORT" split into its text parts, for the OpenIGTLink client (which resolves the host
// itself; protocol_io::parse_endpoint resolves to an address, which the client cannot take).
// "[::1]:18944" gives "::1". False for a missing host or a port outside 0–65535.
#pragma once

#include <exception>
#include <string>

namespace sonoservo::host {

inline bool split_host_port(const std::string& s, std::string& host, int& port) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  host = s.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  try {
    std::size_t used = 0;
    port = std::stoi(s.substr(colon + 1), &used);
    return used == s.size() - colon - 1 && port >= 0 && port <= 65535;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace sonoservo::host
