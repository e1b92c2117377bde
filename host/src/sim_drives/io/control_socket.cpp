#include "sim_drives/io/control_socket.hpp"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

#include "sonoservo/protocol_io/errno_text.hpp"

namespace sonoservo::host::sim_drives {
namespace {

constexpr std::size_t kMaxClients = 8;
constexpr std::size_t kMaxLine = 512;

}  // namespace

bool ControlSocket::open(const std::string& path, std::string& error) {
  close();
  sockaddr_un addr{};
  if (path.empty() || path.size() >= sizeof(addr.sun_path)) {
    error = "control socket path must be 1 … " + std::to_string(sizeof(addr.sun_path) - 1) +
            " characters";
    return false;
  }
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      error = path + ": exists and is not a socket (refusing to replace it)";
      return false;
    }
    (void)::unlink(path.c_str());
  }
  listen_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_ < 0) {
    error = std::string("socket: ") + protocol_io::errno_text(errno);
    return false;
  }
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  // sockaddr_un is passed as the generic sockaddr the API takes.
  if (::bind(listen_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0 ||
      ::listen(listen_, 4) != 0) {
    error = path + ": " + protocol_io::errno_text(errno);
    ::close(listen_);
    listen_ = -1;
    return false;
  }
  path_ = path;
  return true;
}

void ControlSocket::close() {
  for (Client& c : clients_) ::close(c.fd);
  clients_.clear();
  if (listen_ >= 0) {
    ::close(listen_);
    listen_ = -1;
    (void)::unlink(path_.c_str());
  }
}

void ControlSocket::add_pollfds(std::vector<pollfd>& fds) const {
  if (listen_ < 0) return;
  fds.push_back(pollfd{listen_, POLLIN, 0});
  for (const Client& c : clients_) fds.push_back(pollfd{c.fd, POLLIN, 0});
}

std::size_t ControlSocket::service(const Handler& handler) {
  if (listen_ < 0) return 0;
  for (;;) {
    const int fd = ::accept4(listen_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) break;
    if (clients_.size() >= kMaxClients) {
      const char msg[] = "error: too many control connections\n";
      (void)::send(fd, msg, sizeof(msg) - 1, MSG_NOSIGNAL);
      ::close(fd);
      continue;
    }
    clients_.push_back(Client{fd, {}});
  }
  std::size_t handled = 0;
  std::array<char, 1024> buf{};
  for (std::size_t i = 0; i < clients_.size();) {
    Client& c = clients_[i];
    bool closed = false;
    for (;;) {
      const ssize_t n = ::recv(c.fd, buf.data(), buf.size(), 0);
      if (n == 0) closed = true;
      if (n <= 0) {
        if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) closed = true;
        break;
      }
      c.partial.append(buf.data(), static_cast<std::size_t>(n));
    }
    std::size_t nl = 0;
    while ((nl = c.partial.find('\n')) != std::string::npos) {
      std::string line = c.partial.substr(0, nl);
      c.partial.erase(0, nl + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") == std::string::npos) continue;
      std::string reply = handler(line);
      reply += '\n';
      (void)::send(c.fd, reply.data(), reply.size(), MSG_NOSIGNAL);
      ++handled;
    }
    if (c.partial.size() > kMaxLine) {
      const char msg[] = "error: line too long\n";
      (void)::send(c.fd, msg, sizeof(msg) - 1, MSG_NOSIGNAL);
      c.partial.clear();
    }
    if (closed) {
      ::close(c.fd);
      clients_.erase(clients_.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  }
  return handled;
}

}  // namespace sonoservo::host::sim_drives
