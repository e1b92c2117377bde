#include "igtl/server.hpp"

#include <poll.h>

#include <algorithm>
#include <chrono>

#include "igtl/codec.hpp"
#include "igtl/peer.hpp"
#include "igtl/tcp.hpp"

namespace sonoservo::igtl {
using tcp::now_ms;

Server::Server(const Limits& limits, std::size_t max_clients)
    : limits_(limits), max_clients_(max_clients) {}

Server::~Server() {
  close();
}

bool Server::open(const std::string& bind_host, int port, std::string& error) {
  close();
  listen_fd_ = tcp::listen_on(bind_host, port, port_, error);
  if (listen_fd_ < 0) port_ = -1;
  return listen_fd_ >= 0;
}

void Server::close() {
  counters_.disconnects += peers_.size();
  peers_.clear();
  tcp::close_fd(listen_fd_);
  port_ = -1;
}

void Server::drop(std::size_t i, const std::string& why) {
  last_error_ = why;
  ++counters_.disconnects;
  peers_.erase(peers_.begin() + static_cast<std::ptrdiff_t>(i));
}

void Server::accept_pending(std::int64_t now) {
  for (int k = 0; k < 64; ++k) {  // bounded: the rest wait for the next sweep
    int fd = tcp::accept_one(listen_fd_);
    if (fd < 0) return;
    ++counters_.connects;
    if (peers_.size() >= max_clients_) {
      tcp::close_fd(fd);
      ++counters_.disconnects;
      last_error_ = "client refused: " + std::to_string(max_clients_) + " clients connected";
      continue;
    }
    peers_.push_back(std::make_unique<Peer>(fd, limits_, now));
  }
}

void Server::sweep(std::vector<Message>& out, std::int64_t now, const std::vector<short>& revents) {
  // revents[i + 1] belongs to peers_[i] as they were when poll() was called; new peers have
  // none yet and are read on the next sweep.
  const std::size_t polled = revents.size() - 1;
  for (std::size_t i = std::min(polled, peers_.size()); i-- > 0;) {
    Peer& p = *peers_[i];
    std::string why;
    const short ev = revents[i + 1];
    if ((ev & (POLLIN | POLLHUP | POLLERR)) != 0 && !p.read(out, counters_, now, why)) {
      drop(i, why);
      continue;
    }
    if (p.wants_write() && !p.flush(counters_, why)) {
      drop(i, why);
      continue;
    }
    if (p.stalled(now)) {
      ++counters_.stalled;
      drop(i, "client stalled mid-message");
    }
  }
}

void Server::poll(std::vector<Message>& out, int timeout_ms) {
  if (listen_fd_ < 0) return;
  const std::size_t before = out.size();
  const std::int64_t deadline = now_ms() + std::max(timeout_ms, 0);
  std::vector<pollfd> fds;
  std::vector<short> revents;
  for (int round = 0;; ++round) {
    fds.clear();
    fds.reserve(peers_.size() + 1);
    fds.push_back({listen_fd_, POLLIN, 0});
    for (const auto& p : peers_) {
      fds.push_back({p->fd(), static_cast<short>(POLLIN | (p->wants_write() ? POLLOUT : 0)), 0});
    }
    const std::int64_t now = now_ms();
    // Wake in time to notice a stalled client even when nothing arrives.
    const std::int64_t wait =
        round == 0 && timeout_ms <= 0 ? 0 : std::max<std::int64_t>(0, deadline - now);
    const int rc = ::poll(fds.data(), fds.size(),
                          static_cast<int>(std::min<std::int64_t>(wait, limits_.stall_timeout_ms)));
    const std::int64_t t = now_ms();
    revents.assign(fds.size(), 0);
    if (rc > 0) {
      for (std::size_t i = 0; i < fds.size(); ++i) revents[i] = fds[i].revents;
    }
    sweep(out, t, revents);
    if (rc > 0 && (revents[0] & POLLIN) != 0) accept_pending(t);
    if (out.size() > before || t >= deadline) return;
  }
}

int Server::broadcast(const std::shared_ptr<const Packed>& p) {
  int n = 0;
  for (std::size_t i = peers_.size(); i-- > 0;) {
    if (!peers_[i]->queue(p)) {
      ++counters_.send_dropped;
      continue;
    }
    ++counters_.sent;
    ++n;
    std::string why;
    if (!peers_[i]->flush(counters_, why)) {
      drop(i, why);
      --n;
    }
  }
  return n;
}

int Server::send(const Message& m) {
  auto p = std::make_shared<Packed>();
  if (!encode(m, *p, last_error_)) return 0;
  return broadcast(p);
}

int Server::send_transform(const std::string& device, const Eigen::Isometry3d& T,
                           std::int64_t timestamp_ns) {
  auto p = std::make_shared<Packed>();
  if (!encode(TransformMsg{device, timestamp_ns, T}, *p, last_error_)) return 0;
  return broadcast(p);
}

int Server::send_image(const std::string& device, const volume::Volume& v,
                       const Eigen::Isometry3d& T_ref_image, std::int64_t timestamp_ns) {
  auto p = std::make_shared<Packed>();
  if (!encode_image(device, v, T_ref_image, timestamp_ns, *p, last_error_)) return 0;
  return broadcast(p);
}

int Server::send_position(const std::string& device, const Eigen::Vector3d& position_mm,
                          const Eigen::Quaterniond& orientation, std::int64_t timestamp_ns) {
  auto p = std::make_shared<Packed>();
  if (!encode(PositionMsg{device, timestamp_ns, position_mm, orientation}, *p, last_error_))
    return 0;
  return broadcast(p);
}

int Server::send_point(const std::string& device, const std::vector<PointMsg::Point>& points,
                       std::int64_t timestamp_ns) {
  auto p = std::make_shared<Packed>();
  if (!encode(PointMsg{device, timestamp_ns, points}, *p, last_error_)) return 0;
  return broadcast(p);
}

int Server::send_status(const std::string& device, int code, std::int64_t subcode,
                        const std::string& error_name, const std::string& status,
                        std::int64_t timestamp_ns) {
  auto p = std::make_shared<Packed>();
  if (!encode(StatusMsg{device, timestamp_ns, code, subcode, error_name, status}, *p, last_error_))
    return 0;
  return broadcast(p);
}

}  // namespace sonoservo::igtl
