#include "igtl/client.hpp"

#include <poll.h>

#include <algorithm>
#include <chrono>

#include "igtl/codec.hpp"
#include "igtl/peer.hpp"
#include "igtl/tcp.hpp"

namespace sonoservo::igtl {
using tcp::now_ms;

Client::Client(const Limits& limits, const Reconnect& reconnect)
    : limits_(limits), reconnect_(reconnect), backoff_ms_(reconnect.initial_backoff_ms) {}

Client::~Client() {
  disconnect();
}

void Client::disconnect() {
  if (peer_) ++counters_.disconnects;
  peer_.reset();
  tcp::close_fd(connecting_fd_);
  active_ = false;
}

void Client::connected_now(std::int64_t now) {
  peer_ = std::make_unique<Peer>(connecting_fd_, limits_, now);
  connecting_fd_ = -1;
  ++counters_.connects;
  backoff_ms_ = reconnect_.initial_backoff_ms;
}

void Client::attempt_failed(std::int64_t now, const std::string& why) {
  tcp::close_fd(connecting_fd_);
  last_error_ = why;
  next_attempt_ms_ = now + backoff_ms_;
  backoff_ms_ = std::min(backoff_ms_ * 2, reconnect_.max_backoff_ms);
}

void Client::lost(std::int64_t now, const std::string& why) {
  peer_.reset();
  ++counters_.disconnects;
  last_error_ = why;
  next_attempt_ms_ = now + backoff_ms_;
  backoff_ms_ = std::min(backoff_ms_ * 2, reconnect_.max_backoff_ms);
}

void Client::start_attempt(std::int64_t now) {
  bool done = false;
  std::string why;
  connecting_fd_ = tcp::connect_start(target_, done, why);
  if (connecting_fd_ < 0) {
    attempt_failed(now, why);
    return;
  }
  attempt_deadline_ms_ = now + reconnect_.connect_timeout_ms;
  if (done) connected_now(now);
}

bool Client::connect(const std::string& host, int port, std::string& error) {
  disconnect();
  if (port < 1 || port > 65535) {
    error = "port " + std::to_string(port) + " out of 1..65535";
    return false;
  }
  if (!protocol_io::resolve(host, static_cast<std::uint16_t>(port), target_, error)) return false;
  active_ = true;
  backoff_ms_ = reconnect_.initial_backoff_ms;
  const std::int64_t start = now_ms();
  start_attempt(start);
  // Wait for this one attempt, bounded by its deadline.
  while (connecting_fd_ >= 0) {
    const std::int64_t left = attempt_deadline_ms_ - now_ms();
    if (left <= 0) {
      attempt_failed(now_ms(), "connect: timed out");
      break;
    }
    pollfd p{connecting_fd_, POLLOUT, 0};
    if (::poll(&p, 1, static_cast<int>(left)) > 0) {
      std::string why;
      if (tcp::connect_finish(connecting_fd_, why)) {
        connected_now(now_ms());
      } else {
        attempt_failed(now_ms(), why);
      }
    }
  }
  if (!peer_) error = last_error_;
  return peer_ != nullptr;
}

void Client::poll(std::vector<Message>& out, int timeout_ms) {
  const std::size_t before = out.size();
  const std::int64_t deadline = now_ms() + std::max(timeout_ms, 0);
  for (int round = 0;; ++round) {
    std::int64_t now = now_ms();
    if (active_ && !peer_ && connecting_fd_ < 0 && now >= next_attempt_ms_) start_attempt(now);
    pollfd p{-1, 0, 0};
    std::int64_t wake = deadline;
    if (peer_) {
      p = {peer_->fd(), static_cast<short>(POLLIN | (peer_->wants_write() ? POLLOUT : 0)), 0};
      wake = std::min<std::int64_t>(wake, now + limits_.stall_timeout_ms);
    } else if (connecting_fd_ >= 0) {
      p = {connecting_fd_, POLLOUT, 0};
      wake = std::min(wake, attempt_deadline_ms_);
    } else if (active_) {
      wake = std::min(wake, next_attempt_ms_);
    }
    const std::int64_t wait =
        round == 0 && timeout_ms <= 0 ? 0 : std::max<std::int64_t>(0, wake - now);
    const int rc = ::poll(&p, p.fd >= 0 ? 1 : 0, static_cast<int>(wait));
    now = now_ms();
    std::string why;
    if (peer_) {
      const bool readable = rc > 0 && (p.revents & (POLLIN | POLLHUP | POLLERR)) != 0;
      const bool ok = (!readable || peer_->read(out, counters_, now, why)) &&
                      (!peer_->wants_write() || peer_->flush(counters_, why));
      if (!ok) {
        lost(now, why);
      } else if (peer_->stalled(now)) {
        ++counters_.stalled;
        lost(now, "server stalled mid-message");
      }
    } else if (connecting_fd_ >= 0) {
      if (rc > 0) {
        if (tcp::connect_finish(connecting_fd_, why)) {
          connected_now(now);
        } else {
          attempt_failed(now, why);
        }
      } else if (now >= attempt_deadline_ms_) {
        attempt_failed(now, "connect: timed out");
      }
    }
    if (out.size() > before || now >= deadline) return;
  }
}

bool Client::send_packed(const std::shared_ptr<const Packed>& p) {
  if (!peer_) {
    ++counters_.send_dropped;
    last_error_ = "not connected";
    return false;
  }
  if (!peer_->queue(p)) {
    ++counters_.send_dropped;
    last_error_ = "send backlog full";
    return false;
  }
  ++counters_.sent;
  std::string why;
  if (!peer_->flush(counters_, why)) {
    lost(now_ms(), why);
    return false;
  }
  return true;
}

bool Client::send(const Message& m) {
  auto p = std::make_shared<Packed>();
  return encode(m, *p, last_error_) && send_packed(p);
}

bool Client::send_transform(const std::string& device, const Eigen::Isometry3d& T,
                            std::int64_t timestamp_ns) {
  auto p = std::make_shared<Packed>();
  return encode(TransformMsg{device, timestamp_ns, T}, *p, last_error_) && send_packed(p);
}

bool Client::send_image(const std::string& device, const volume::Volume& v,
                        const Eigen::Isometry3d& T_ref_image, std::int64_t timestamp_ns) {
  auto p = std::make_shared<Packed>();
  return encode_image(device, v, T_ref_image, timestamp_ns, *p, last_error_) && send_packed(p);
}

bool Client::send_position(const std::string& device, const Eigen::Vector3d& position_mm,
                           const Eigen::Quaterniond& orientation, std::int64_t timestamp_ns) {
  auto p = std::make_shared<Packed>();
  return encode(PositionMsg{device, timestamp_ns, position_mm, orientation}, *p, last_error_) &&
         send_packed(p);
}

bool Client::send_point(const std::string& device, const std::vector<PointMsg::Point>& points,
                        std::int64_t timestamp_ns) {
  auto p = std::make_shared<Packed>();
  return encode(PointMsg{device, timestamp_ns, points}, *p, last_error_) && send_packed(p);
}

bool Client::send_status(const std::string& device, int code, std::int64_t subcode,
                         const std::string& error_name, const std::string& status,
                         std::int64_t timestamp_ns) {
  auto p = std::make_shared<Packed>();
  return encode(StatusMsg{device, timestamp_ns, code, subcode, error_name, status}, *p,
                last_error_) &&
         send_packed(p);
}

}  // namespace sonoservo::igtl
