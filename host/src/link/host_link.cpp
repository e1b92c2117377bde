#include "link/host_link.hpp"

#include <netinet/in.h>

namespace sonoservo::host {

HostLink::HostLink(const protocol::Key& key, const protocol::EndpointConfig& cfg,
                   protocol::RandomSource rng)
    : ep_(protocol::Role::kHost, key, cfg, rng) {}

bool HostLink::open(const protocol_io::Address& controller, std::string& error) {
  controller_ = controller;
  protocol_io::Address local;
  const bool v6 = controller.storage.ss_family == AF_INET6;
  if (!protocol_io::resolve(v6 ? "::" : "0.0.0.0", 0, local, error)) return false;
  return sock_.open(local, error);
}

void HostLink::transmit(std::size_t n) {
  if (sock_.send(std::span(tx_.data(), n), controller_) != protocol_io::IoStatus::kOk) {
    ++send_failures_;
  }
}

void HostLink::tick(std::int64_t now_ns) {
  const std::size_t n = ep_.poll(now_ns, tx_);
  if (n > 0) transmit(n);
}

protocol::SendResult HostLink::send(const protocol::Message& m, std::int64_t now_ns) {
  auto s = ep_.send(m, now_ns, tx_);
  if (s.ok()) transmit(s.len);
  return s;
}

bool HostLink::receive_one(std::int64_t now_ns, protocol::RxResult& r) {
  protocol_io::Address from;
  std::size_t n = 0;
  while (true) {
    if (sock_.receive(rx_, n, from) != protocol_io::IoStatus::kOk) return false;
    if (from == controller_) break;
    ++foreign_;
  }
  r = ep_.receive(std::span(rx_.data(), n), now_ns, scratch_);
  return true;
}

}  // namespace sonoservo::host
