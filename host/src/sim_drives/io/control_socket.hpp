// The simulator's control socket: a UNIX stream socket at a path, line commands in, one reply
// line ("ok …" / "error: …") out per command. Several clients may connect; each line is
// handled as it completes. Non-blocking throughout; the event loop polls the descriptors.
#pragma once

#include <poll.h>

#include <functional>
#include <string>
#include <vector>

namespace sonoservo::host::sim_drives {

class ControlSocket {
 public:
  using Handler = std::function<std::string(const std::string& line)>;

  ControlSocket() = default;
  ~ControlSocket() { close(); }
  ControlSocket(const ControlSocket&) = delete;
  ControlSocket& operator=(const ControlSocket&) = delete;

  /// Listens at `path` (a stale socket there is removed; any other file is an error).
  bool open(const std::string& path, std::string& error);
  /// Closes every connection and removes the socket file.
  void close();
  [[nodiscard]] bool is_open() const { return listen_ >= 0; }

  /// Appends the descriptors to wait on (POLLIN).
  void add_pollfds(std::vector<pollfd>& fds) const;
  /// Accepts connections, reads what arrived, answers every complete line with `handler`.
  /// Returns the number of commands handled.
  std::size_t service(const Handler& handler);

 private:
  struct Client {
    int fd = -1;
    std::string partial;
  };

  int listen_ = -1;
  std::string path_;
  std::vector<Client> clients_;
};

}  // namespace sonoservo::host::sim_drives
