// OpenIGTLink server (OS shell): listens on TCP, serves several clients at once (3D Slicer,
// PLUS, …), decodes what they send and sends them tracked poses and volumes. Single-threaded:
// everything happens inside poll() and the send_* calls (docs/openigtlink.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "igtl/messages.hpp"

namespace sonoservo::igtl {

class Peer;
class Packed;

class Server {
 public:
  /// `max_clients`: connections beyond it are accepted and closed at once (counted).
  explicit Server(const Limits& limits = {}, std::size_t max_clients = 16);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Listens on `bind_host` ("" = all IPv4 addresses, "127.0.0.1", "::1", a name) and `port`
  /// (kDefaultPort = 18944; 0 = ephemeral). False with `error` (port taken, bad host, …).
  bool open(const std::string& bind_host, int port, std::string& error);
  /// Closes the listener and every client.
  void close();
  bool is_open() const { return listen_fd_ >= 0; }
  /// The bound port (after open()); -1 before.
  int port() const { return port_; }

  /// Accepts new clients and reads every complete message from all of them, appending the
  /// decoded ones to `out`. Returns as soon as a sweep has produced a message, else after at
  /// most `timeout_ms` (0: one non-blocking sweep). A client that disconnects, sends a bad
  /// header, a body over the limit, or stalls mid-message is dropped and counted; the others go
  /// on. Also writes pending sends.
  void poll(std::vector<Message>& out, int timeout_ms);

  /// Sends to every connected client; returns how many had it queued (a client whose backlog
  /// is full skips it, counted in send_dropped). 0 with last_error() on a bad argument.
  int send_transform(const std::string& device, const Eigen::Isometry3d& T,
                     std::int64_t timestamp_ns);
  int send_image(const std::string& device, const volume::Volume& v,
                 const Eigen::Isometry3d& T_ref_image, std::int64_t timestamp_ns);
  int send_position(const std::string& device, const Eigen::Vector3d& position_mm,
                    const Eigen::Quaterniond& orientation, std::int64_t timestamp_ns);
  int send_point(const std::string& device, const std::vector<PointMsg::Point>& points,
                 std::int64_t timestamp_ns);
  int send_status(const std::string& device, int code, std::int64_t subcode,
                  const std::string& error_name, const std::string& status,
                  std::int64_t timestamp_ns);
  /// Any message.
  int send(const Message& m);

  std::size_t clients() const { return peers_.size(); }
  const Counters& counters() const { return counters_; }
  /// Why the last client was dropped or the last send refused ("" if never).
  const std::string& last_error() const { return last_error_; }

 private:
  int broadcast(const std::shared_ptr<const Packed>& p);
  void accept_pending(std::int64_t now_ms);
  void drop(std::size_t i, const std::string& why);
  void sweep(std::vector<Message>& out, std::int64_t now_ms, const std::vector<short>& revents);

  Limits limits_;
  std::size_t max_clients_;
  int listen_fd_ = -1;
  int port_ = -1;
  std::vector<std::unique_ptr<Peer>> peers_;
  Counters counters_;
  std::string last_error_;
};

}  // namespace sonoservo::igtl
