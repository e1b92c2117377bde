// Non-blocking TCP sockets for the OpenIGTLink endpoints (OS shell over POSIX sockets, IPv4 and
// IPv6). The library's own socket classes block in connect() without a timeout, send without
// MSG_NOSIGNAL and cannot tell a timeout from a closed peer, so the endpoints keep their own.
#pragma once

#include <cstdint>
#include <string>

#include "sonoservo/protocol_io/udp.hpp"

namespace sonoservo::igtl::tcp {

/// Listens on `host` ("" = every IPv4 address) and `port` (0 = ephemeral). Returns the
/// non-blocking fd and sets `bound_port`, or -1 with `error`.
int listen_on(const std::string& host, int port, int& bound_port, std::string& error);

/// Accepts one pending connection (non-blocking, TCP_NODELAY); -1 when none is pending.
int accept_one(int listen_fd);

/// Starts a non-blocking connect. Returns the fd (`done` true when already connected) or -1
/// with `error`.
int connect_start(const protocol_io::Address& to, bool& done, std::string& error);

/// After the fd polled writable: true when the connection is up, else false with `error`.
bool connect_finish(int fd, std::string& error);

/// Closes `fd` if it is open and sets it to -1.
void close_fd(int& fd);
/// Monotonic time [ms] (steady_clock), for the endpoints' timeouts and backoff.
std::int64_t now_ms();

}  // namespace sonoservo::igtl::tcp
