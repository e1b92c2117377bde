// OpenIGTLink client (OS shell): connects to a PLUS server or any OpenIGTLink server, decodes
// what it sends, sends poses back, and reconnects with a bounded backoff when the peer goes
// away. Single-threaded: everything happens inside connect(), poll() and the send_* calls.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "igtl/messages.hpp"
#include "sonoservo/protocol_io/udp.hpp"

namespace sonoservo::igtl {

class Peer;
class Packed;

/// How the client waits between connection attempts.
struct Reconnect {
  int connect_timeout_ms = 2000;  ///< one attempt gives up after this
  int initial_backoff_ms = 100;   ///< wait after the first failure or loss
  int max_backoff_ms = 2000;      ///< the wait doubles up to this
};

class Client {
 public:
  explicit Client(const Limits& limits = {}, const Reconnect& reconnect = {});
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  /// Resolves `host`:`port` and makes one attempt, waiting at most connect_timeout_ms. False
  /// with `error` if the host does not resolve (nothing more happens) or the attempt failed
  /// (then poll() keeps trying with backoff until disconnect()).
  bool connect(const std::string& host, int port, std::string& error);
  /// Closes the connection and stops reconnecting.
  void disconnect();

  /// Reads every complete message, appending the decoded ones to `out`; reconnects when due.
  /// Returns as soon as a sweep has produced a message, else after at most `timeout_ms`.
  void poll(std::vector<Message>& out, int timeout_ms);

  /// Queue one message to the server; false (counted in send_dropped) when not connected or
  /// the backlog is full, or on a bad argument (last_error()).
  bool send_transform(const std::string& device, const Eigen::Isometry3d& T,
                      std::int64_t timestamp_ns);
  bool send_image(const std::string& device, const volume::Volume& v,
                  const Eigen::Isometry3d& T_ref_image, std::int64_t timestamp_ns);
  bool send_position(const std::string& device, const Eigen::Vector3d& position_mm,
                     const Eigen::Quaterniond& orientation, std::int64_t timestamp_ns);
  bool send_point(const std::string& device, const std::vector<PointMsg::Point>& points,
                  std::int64_t timestamp_ns);
  bool send_status(const std::string& device, int code, std::int64_t subcode,
                   const std::string& error_name, const std::string& status,
                   std::int64_t timestamp_ns);
  bool send(const Message& m);

  bool connected() const { return peer_ != nullptr; }
  const Counters& counters() const { return counters_; }
  /// Why the last connection failed or ended, or the last send was refused.
  const std::string& last_error() const { return last_error_; }

 private:
  bool send_packed(const std::shared_ptr<const Packed>& p);
  void start_attempt(std::int64_t now);
  void attempt_failed(std::int64_t now, const std::string& why);
  void lost(std::int64_t now, const std::string& why);
  void connected_now(std::int64_t now);

  Limits limits_;
  Reconnect reconnect_;
  bool active_ = false;  // a target is set: keep connected
  protocol_io::Address target_;
  int connecting_fd_ = -1;
  std::int64_t attempt_deadline_ms_ = 0;
  std::int64_t next_attempt_ms_ = 0;
  int backoff_ms_ = 0;
  std::unique_ptr<Peer> peer_;
  Counters counters_;
  std::string last_error_;
};

}  // namespace sonoservo::igtl
