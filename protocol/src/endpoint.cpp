#include "sonoservo/protocol/endpoint.hpp"

#include <algorithm>
#include <limits>

#include "sonoservo/protocol/wire.hpp"

namespace sonoservo::protocol {
namespace {

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::min();
// The host opens a new session once it has sent this many frames in the current one.
constexpr std::uint32_t kReopenSeq = 0xFFFF0000U;

Direction own_direction(Role r) {
  return r == Role::kHost ? Direction::kHostToController : Direction::kControllerToHost;
}
Direction peer_direction(Role r) {
  return r == Role::kHost ? Direction::kControllerToHost : Direction::kHostToController;
}

bool role_sends(Role r, MsgType t) {
  const TypeDirection d = direction_of(t);
  return r == Role::kHost ? d.host_to_controller : d.controller_to_host;
}

}  // namespace

Endpoint::Endpoint(Role role, const Key& psk, const EndpointConfig& cfg, RandomSource rng)
    : hs_tx_(derive_handshake_key(psk, own_direction(role))),
      hs_rx_(derive_handshake_key(psk, peer_direction(role))),
      cfg_(cfg),
      rng_(rng),
      last_rx_ns_(kNever),
      psk_(psk),
      role_(role),
      want_hello_(role == Role::kHost) {
  // Idempotent and thread safe; selects libsodium's fastest BLAKE2b and seeds its RNG.
  (void)crypto_init();
}

void Endpoint::fill_random(std::span<std::uint8_t> out) {
  if (rng_.fn != nullptr) {
    rng_.fn(rng_.ctx, out);
  } else {
    random_bytes(out);
  }
}

void Endpoint::open_session(Session& s, std::uint32_t id, const Nonce& host_nonce,
                            const Nonce& controller_nonce) {
  s.id = id;
  s.tx.set(derive_session_key(psk_, own_direction(role_), host_nonce, controller_nonce, id));
  s.rx.set(derive_session_key(psk_, peer_direction(role_), host_nonce, controller_nonce, id));
  s.window.reset();
  s.tx_seq = 0;
}

void Endpoint::count(RxError e) {
  switch (e) {
    case RxError::kNone:
      ++counters_.rx_accepted;
      break;
    case RxError::kShort:
      ++counters_.rx_short;
      break;
    case RxError::kLong:
      ++counters_.rx_long;
      break;
    case RxError::kBadMagic:
      ++counters_.rx_bad_magic;
      break;
    case RxError::kBadVersion:
      ++counters_.rx_bad_version;
      break;
    case RxError::kBadLength:
      ++counters_.rx_bad_length;
      break;
    case RxError::kBadMac:
      ++counters_.rx_bad_mac;
      break;
    case RxError::kNoSession:
      ++counters_.rx_no_session;
      break;
    case RxError::kReplay:
      ++counters_.rx_replay;
      break;
    case RxError::kTooOld:
      ++counters_.rx_too_old;
      break;
    case RxError::kWrongDirection:
      ++counters_.rx_wrong_direction;
      break;
    case RxError::kUnknownType:
      ++counters_.rx_unknown_type;
      break;
    case RxError::kBadField:
      ++counters_.rx_bad_field;
      break;
    case RxError::kStaleHandshake:
      ++counters_.rx_stale_handshake;
      break;
  }
}

SendResult Endpoint::finish(std::uint8_t type, std::size_t payload_len, std::uint32_t session_id,
                            std::uint32_t& seq, const MacKey& key, std::span<std::uint8_t> out) {
  SendResult r;
  if (seq == std::numeric_limits<std::uint32_t>::max()) {
    r.error = SendError::kSeqExhausted;
    return r;
  }
  Header h;
  h.type = type;
  h.payload_len = static_cast<std::uint16_t>(payload_len);
  h.session_id = session_id;
  h.seq = ++seq;
  ++counters_.tx_frames;
  r.len = seal_in_place(h, key, out);
  return r;
}

SendResult Endpoint::seal_message(const Message& m, std::uint32_t session_id, std::uint32_t& seq,
                                  const MacKey& key, std::span<std::uint8_t> out) {
  SendResult r;
  if (out.size() < kMaxFrame) {
    r.error = SendError::kBufferTooSmall;
    return r;
  }
  std::size_t n = 0;
  r.codec = encode_payload(m, out.subspan(kHeaderSize, kMaxPayload), n);
  if (!r.codec.ok()) {
    r.error = SendError::kInvalid;
    return r;
  }
  return finish(static_cast<std::uint8_t>(type_of(m)), n, session_id, seq, key, out);
}

// Replies to frames we could not authenticate (unknown version, unknown session) are signed
// with the handshake key and rate limited, so a flood of garbage cannot turn into a flood of
// replies.
std::size_t Endpoint::unauth_reply(Reason reason, const Header& h, std::int64_t now_ns,
                                   std::span<std::uint8_t> reply) {
  if (role_ != Role::kController || reply.size() < kMaxFrame) return 0;
  if (unauth_replied_ && now_ns - last_unauth_reply_ns_ < cfg_.unauth_reply_interval_ns) {
    ++counters_.replies_suppressed;
    return 0;
  }
  Nack n;
  n.ref_seq = h.seq;
  n.ref_session = h.session_id;
  n.ref_type = h.type;
  n.reason = reason;
  const std::size_t len = seal_message(n, 0, hs_seq_, hs_tx_, reply).len;
  if (len > 0) {
    unauth_replied_ = true;
    last_unauth_reply_ns_ = now_ns;
  }
  return len;
}

std::size_t Endpoint::in_session_nack(const Header& h, std::span<const std::uint8_t> payload,
                                      const CodecResult& c, std::span<std::uint8_t> reply) {
  if (role_ != Role::kController || reply.size() < kMaxFrame) return 0;
  Nack n;
  // GOAL and COMMAND both carry their id in the first four payload bytes.
  const bool has_id = h.type == static_cast<std::uint8_t>(MsgType::kGoal) ||
                      h.type == static_cast<std::uint8_t>(MsgType::kCommand);
  if (has_id && payload.size() >= 4) n.request_id = load_u32(payload.data());
  if (h.type == static_cast<std::uint8_t>(MsgType::kCommand) && payload.size() >= 5) {
    n.command = payload[4];
  }
  n.ref_seq = h.seq;
  n.ref_session = h.session_id;
  n.ref_type = h.type;
  n.reason = c.reason;
  n.detail = c.field;
  return seal_message(n, session_.id, session_.tx_seq, session_.tx, reply).len;
}

RxResult Endpoint::receive(std::span<const std::uint8_t> frame, std::int64_t now_ns,
                           std::span<std::uint8_t> reply) {
  RxResult r;
  ++counters_.rx_frames;
  auto done = [this, &r](RxError e) -> RxResult& {
    r.error = e;
    count(e);
    return r;
  };

  switch (check_datagram(frame, r.header)) {
    case FrameError::kNone:
      break;
    case FrameError::kShort:
      return done(RxError::kShort);
    case FrameError::kLong:
      return done(RxError::kLong);
    case FrameError::kBadMagic:
      return done(RxError::kBadMagic);
    case FrameError::kBadLength:
      return done(RxError::kBadLength);
    case FrameError::kBadVersion:
      r.reply_len = unauth_reply(Reason::kUnsupportedVersion, r.header, now_ns, reply);
      return done(RxError::kBadVersion);
  }
  const Header& h = r.header;
  const auto payload = frame.subspan(kHeaderSize, h.payload_len);

  // Select the key the frame claims to be under.
  Session* s = nullptr;
  bool via_pending = false;
  if (h.session_id == 0) {
    if (!verify_frame(frame, hs_rx_)) return done(RxError::kBadMac);
  } else {
    if (active_ && h.session_id == session_.id) {
      s = &session_;
    } else if (pending_ && h.session_id == pending_session_.id) {
      s = &pending_session_;
      via_pending = true;
    } else {
      r.reply_len = unauth_reply(Reason::kNoSession, h, now_ns, reply);
      return done(RxError::kNoSession);
    }
    if (!verify_frame(frame, s->rx)) return done(RxError::kBadMac);
    switch (s->window.check(h.seq)) {
      case ReplayVerdict::kFresh:
        break;
      case ReplayVerdict::kReordered:
        r.reordered = true;
        ++counters_.rx_reordered;
        break;
      case ReplayVerdict::kDuplicate:
        return done(RxError::kReplay);
      case ReplayVerdict::kTooOld:
      case ReplayVerdict::kInvalid:
        return done(RxError::kTooOld);
    }
    s->window.accept(h.seq);
    if (via_pending) {
      // The host proved it holds the keys of the session we offered: make it the session.
      session_ = pending_session_;
      active_ = true;
      pending_ = false;
      r.session_opened = true;
      ++counters_.sessions_opened;
      hb_due_now_ = true;
      rtt_ns_ = -1;
      peer_hb_time_ns_ = 0;
    }
    last_rx_ns_ = now_ns;
  }

  // Authentic from here on.
  if (!is_known_type(h.type)) return done(RxError::kUnknownType);
  const auto type = static_cast<MsgType>(h.type);
  const bool handshake_type = type == MsgType::kHello || type == MsgType::kWelcome;
  const bool allowed_in_handshake = handshake_type || type == MsgType::kNack;
  if (!role_sends(role_ == Role::kHost ? Role::kController : Role::kHost, type) ||
      (h.session_id == 0 && !allowed_in_handshake) || (h.session_id != 0 && handshake_type)) {
    return done(RxError::kWrongDirection);
  }
  r.codec = decode_payload(h.type, payload, r.message);
  if (!r.codec.ok()) {
    if (h.session_id != 0) r.reply_len = in_session_nack(h, payload, r.codec, reply);
    return done(RxError::kBadField);
  }

  switch (type) {
    case MsgType::kHello:
      handle_hello(std::get<Hello>(r.message), reply, r);
      break;
    case MsgType::kWelcome:
      handle_welcome(std::get<Welcome>(r.message), now_ns, r);
      if (r.error != RxError::kNone) return done(r.error);
      break;
    case MsgType::kHeartbeat:
      handle_heartbeat(std::get<Heartbeat>(r.message), now_ns);
      break;
    case MsgType::kNack:
      if (h.session_id == 0) handle_handshake_nack(std::get<Nack>(r.message));
      break;
    default:
      break;
  }
  r.has_message = true;
  return done(RxError::kNone);
}

void Endpoint::handle_hello(const Hello& m, std::span<std::uint8_t> reply, RxResult& r) {
  if (reply.size() < kMaxFrame) return;
  // The session speaks the highest version both sides know.
  const std::uint8_t version = std::min(m.version_max, kVersionMax);
  if (version < std::max(m.version_min, kVersionMin)) {
    Nack n;
    n.ref_type = static_cast<std::uint8_t>(MsgType::kHello);
    n.reason = Reason::kUnsupportedVersion;
    r.reply_len = seal_message(n, 0, hs_seq_, hs_tx_, reply).len;
    return;
  }
  // A retransmitted HELLO (same nonce) gets the same WELCOME, so a slow link converges.
  if (!pending_ || m.host_nonce != pending_host_nonce_) {
    Welcome w;
    do {
      std::array<std::uint8_t, 4> id{};
      fill_random(id);
      w.session_id = load_u32(id.data());
    } while (w.session_id == 0 || (active_ && w.session_id == session_.id));
    w.host_nonce = m.host_nonce;
    fill_random(w.controller_nonce);
    w.version = version;
    w.n_joints = cfg_.n_joints;
    w.board_id = cfg_.board_id;
    open_session(pending_session_, w.session_id, w.host_nonce, w.controller_nonce);
    pending_ = true;
    pending_host_nonce_ = m.host_nonce;
    pending_welcome_ = w;
  }
  r.reply_len = seal_message(pending_welcome_, 0, hs_seq_, hs_tx_, reply).len;
}

void Endpoint::handle_welcome(const Welcome& m, std::int64_t now_ns, RxResult& r) {
  if (!hello_outstanding_ || m.host_nonce != hello_nonce_) {
    r.error = RxError::kStaleHandshake;
    return;
  }
  if (m.version < kVersionMin || m.version > kVersionMax) {
    // The controller chose a version we never offered: do not open the session.
    r.error = RxError::kBadVersion;
    return;
  }
  open_session(session_, m.session_id, m.host_nonce, m.controller_nonce);
  active_ = true;
  hello_outstanding_ = false;
  want_hello_ = false;
  r.session_opened = true;
  ++counters_.sessions_opened;
  last_rx_ns_ = now_ns;
  hb_due_now_ = true;  // the first heartbeat confirms the session to the controller
  rtt_ns_ = -1;
  peer_hb_time_ns_ = 0;
}

void Endpoint::handle_heartbeat(const Heartbeat& m, std::int64_t now_ns) {
  peer_hb_time_ns_ = m.time_ns;
  peer_hb_rx_ns_ = now_ns;
  // Both times are non-negative (validated) and the echo is one of our own send times, so the
  // differences below cannot overflow; an echo from the future is ignored.
  if (m.echo_time_ns == 0 || m.echo_time_ns > now_ns) return;
  const std::int64_t rtt = now_ns - m.echo_time_ns - static_cast<std::int64_t>(m.echo_hold_ns);
  if (rtt >= 0) {
    rtt_ns_ = rtt;
    clock_offset_ns_ = m.time_ns - (now_ns - rtt / 2);
  }
}

void Endpoint::handle_handshake_nack(const Nack& m) {
  if (m.reason == Reason::kUnsupportedVersion) {
    peer_version_min_ = m.version_min;
    peer_version_max_ = m.version_max;
  } else if (m.reason == Reason::kNoSession && role_ == Role::kHost && active_ &&
             m.ref_session == session_.id && m.ref_seq <= session_.tx_seq) {
    // The controller no longer knows our session (it restarted): open a new one now. The
    // reference to a frame we really sent in this session keeps old NACKs from being replayed.
    reconnect();
  }
}

void Endpoint::reconnect() {
  if (role_ != Role::kHost) return;
  want_hello_ = true;
  hello_outstanding_ = false;
  hello_sent_ = false;
}

std::size_t Endpoint::poll(std::int64_t now_ns, std::span<std::uint8_t> out) {
  if (out.size() < kMaxFrame) return 0;
  if (role_ == Role::kHost) {
    const bool silent = active_ && now_ns - last_rx_ns_ > cfg_.link_timeout_ns;
    // Re-open well before the sequence numbers run out, while the old session still works.
    const bool worn = active_ && session_.tx_seq >= kReopenSeq;
    if ((silent || worn) && !want_hello_) reconnect();
    if (want_hello_ || !active_) {
      if (!hello_outstanding_) {
        fill_random(hello_nonce_);
        hello_outstanding_ = true;
      }
      if (!hello_sent_ || now_ns - last_hello_ns_ >= cfg_.hello_retry_ns) {
        Hello m;
        m.host_nonce = hello_nonce_;
        m.host_id = cfg_.host_id;
        hello_sent_ = true;
        last_hello_ns_ = now_ns;
        return seal_message(m, 0, hs_seq_, hs_tx_, out).len;
      }
    }
  }
  if (!active_) return 0;
  if (!hb_due_now_ && now_ns - last_hb_tx_ns_ < cfg_.heartbeat_period_ns) return 0;
  Heartbeat hb;
  hb.time_ns = now_ns;
  hb.echo_time_ns = peer_hb_time_ns_;
  if (peer_hb_time_ns_ != 0) {
    const std::int64_t hold = now_ns - peer_hb_rx_ns_;
    hb.echo_hold_ns = hold < 0 ? 0U
                      : hold > std::numeric_limits<std::uint32_t>::max()
                          ? 0xFFFFFFFFU
                          : static_cast<std::uint32_t>(hold);
  }
  hb.status = status_;
  hb_due_now_ = false;
  last_hb_tx_ns_ = now_ns;
  return seal_message(hb, session_.id, session_.tx_seq, session_.tx, out).len;
}

SendResult Endpoint::send(const Message& m, std::int64_t /*now_ns*/, std::span<std::uint8_t> out) {
  const MsgType t = type_of(m);
  if (!role_sends(role_, t) || t == MsgType::kHello || t == MsgType::kWelcome) {
    return SendResult{SendError::kWrongDirection, {}, 0};
  }
  if (!active_) return SendResult{SendError::kNoSession, {}, 0};
  return seal_message(m, session_.id, session_.tx_seq, session_.tx, out);
}

SendResult Endpoint::send_raw(std::uint8_t type, std::span<const std::uint8_t> payload,
                              std::span<std::uint8_t> out) {
  if (!active_) return SendResult{SendError::kNoSession, {}, 0};
  if (payload.size() > kMaxPayload || out.size() < kHeaderSize + payload.size() + kTagSize) {
    return SendResult{SendError::kBufferTooSmall, {}, 0};
  }
  std::copy(payload.begin(), payload.end(), out.begin() + kHeaderSize);
  return finish(type, payload.size(), session_.id, session_.tx_seq, session_.tx, out);
}

bool Endpoint::link_up(std::int64_t now_ns, std::int64_t timeout_ns) const {
  return active_ && last_rx_ns_ != kNever && now_ns - last_rx_ns_ <= timeout_ns;
}

}  // namespace sonoservo::protocol
