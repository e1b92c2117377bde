#include "igtl/tcp.hpp"

#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>

#include "sonoservo/protocol_io/errno_text.hpp"

namespace sonoservo::igtl::tcp {
namespace {

void set_nodelay(int fd) {
  const int one = 1;
  (void)::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

std::string os_error(const char* what) {
  const int err = errno;
  std::string s = what;
  s.append(": ").append(protocol_io::errno_text(err));
  return s;
}

}  // namespace

int listen_on(const std::string& host, int port, int& bound_port, std::string& error) {
  if (port < 0 || port > 65535) {
    error = "port " + std::to_string(port) + " out of 0..65535";
    return -1;
  }
  protocol_io::Address addr;
  if (!protocol_io::resolve(host.empty() ? "0.0.0.0" : host, static_cast<std::uint16_t>(port), addr,
                            error))
    return -1;
  int fd = ::socket(addr.storage.ss_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error = os_error("socket");
    return -1;
  }
  const int one = 1;
  (void)::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr.storage), addr.len) != 0) {
    error = os_error("bind");
    error.append(" (").append(addr.to_string()).append(")");
    close_fd(fd);
    return -1;
  }
  if (::listen(fd, 16) != 0) {
    error = os_error("listen");
    close_fd(fd);
    return -1;
  }
  sockaddr_storage got{};
  socklen_t len = sizeof got;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&got), &len) != 0) {
    error = os_error("getsockname");
    close_fd(fd);
    return -1;
  }
  bound_port = got.ss_family == AF_INET6
                   ? ntohs(reinterpret_cast<const sockaddr_in6*>(&got)->sin6_port)
                   : ntohs(reinterpret_cast<const sockaddr_in*>(&got)->sin_port);
  return fd;
}

int accept_one(int listen_fd) {
  const int fd = ::accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (fd >= 0) set_nodelay(fd);
  return fd;
}

int connect_start(const protocol_io::Address& to, bool& done, std::string& error) {
  done = false;
  int fd = ::socket(to.storage.ss_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    error = os_error("socket");
    return -1;
  }
  set_nodelay(fd);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&to.storage), to.len) == 0) {
    done = true;
    return fd;
  }
  if (errno == EINPROGRESS) return fd;
  error = os_error("connect");
  error.append(" (").append(to.to_string()).append(")");
  close_fd(fd);
  return -1;
}

bool connect_finish(int fd, std::string& error) {
  int err = 0;
  socklen_t len = sizeof err;
  if (::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0) {
    error = os_error("getsockopt");
    return false;
  }
  if (err != 0) {
    error = "connect: " + protocol_io::errno_text(err);
    return false;
  }
  return true;
}

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace sonoservo::igtl::tcp
