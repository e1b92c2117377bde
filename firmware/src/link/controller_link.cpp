#include "link/controller_link.hpp"

namespace sonoservo::fw {

ControllerLink::ControllerLink(const protocol::Key& key, const protocol::EndpointConfig& cfg,
                               protocol::RandomSource rng)
    : ep_(protocol::Role::kController, key, cfg, rng) {}

bool ControllerLink::open(const protocol_io::Address& listen, std::string& error) {
  return sock_.open(listen, error);
}

void ControllerLink::transmit(std::span<const std::uint8_t> bytes, const protocol_io::Address& to) {
  if (!to.valid() || sock_.fd() < 0) return;
  if (sock_.send(bytes, to) != protocol_io::IoStatus::kOk) ++send_failures_;
}

void ControllerLink::process(std::span<const std::uint8_t> datagram,
                             const protocol_io::Address& from, std::int64_t now_ns, Inbox& in) {
  const auto r = ep_.receive(datagram, now_ns, reply_);
  // Replies (WELCOME, NACK) go back to where the frame came from; they are either signed
  // answers to authentic frames or rate-limited answers to unauthenticated ones.
  if (r.reply_len > 0) transmit(std::span(reply_.data(), r.reply_len), from);
  if (r.session_opened) {
    in.session_opened = true;
    in.has_goal = false;
    in.n_commands = 0;
  }
  if (!r.ok() || r.header.session_id == 0) return;
  // An authentic frame of the open session: its source is where the host now is.
  peer_ = from;
  if (const auto* g = std::get_if<protocol::Goal>(&r.message)) {
    if (in.has_goal) ++in.goals_superseded;
    in.has_goal = true;
    in.goal = *g;
    in.goal_seq = r.header.seq;
  } else if (const auto* c = std::get_if<protocol::Command>(&r.message)) {
    if (in.n_commands == Inbox::kMaxCommands) {
      ++in.commands_dropped;
      return;
    }
    in.commands[in.n_commands] = *c;
    in.command_seq[in.n_commands] = r.header.seq;
    ++in.n_commands;
  }
}

std::size_t ControllerLink::receive(std::int64_t now_ns, Inbox& in, std::size_t max_frames) {
  std::size_t count = 0;
  protocol_io::Address from;
  while (count < max_frames) {
    std::size_t n = 0;
    if (sock_.receive(rx_, n, from) != protocol_io::IoStatus::kOk) break;
    ++count;
    if (n > protocol::kMaxFrame) ++oversize_;  // truncated; the endpoint refuses it as long
    process(std::span(rx_.data(), n), from, now_ns, in);
  }
  return count;
}

bool ControllerLink::send(const protocol::Message& m, std::int64_t now_ns) {
  if (!peer_.valid()) return false;
  const auto s = ep_.send(m, now_ns, tx_);
  if (!s.ok()) return false;
  transmit(std::span(tx_.data(), s.len), peer_);
  return true;
}

void ControllerLink::tick(std::int64_t now_ns) {
  const std::size_t n = ep_.poll(now_ns, tx_);
  if (n > 0) transmit(std::span(tx_.data(), n), peer_);
}

}  // namespace sonoservo::fw
