#include "cli/session_client.hpp"

#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <variant>

#include "sonoservo/protocol/describe.hpp"

namespace sonoservo::host {

using namespace protocol;  // NOLINT(google-build-using-namespace): the protocol's messages

std::int64_t session_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::int64_t wall_clock_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::int64_t stamp_to_session_ns(std::int64_t stamp_rt_ns, std::int64_t rt_minus_mono_ns) {
  const std::int64_t now = session_now_ns();
  const std::int64_t from_stamp = stamp_rt_ns - rt_minus_mono_ns;
  return (stamp_rt_ns != 0 && std::llabs(from_stamp - now) < 1'000'000'000) ? from_stamp : now;
}

void SessionClient::say(const char* fmt, ...) const {
  if (quiet_) return;
  va_list ap;
  va_start(ap, fmt);
  std::vprintf(fmt, ap);  // NOLINT(clang-analyzer-valist.Uninitialized): va_start above
  va_end(ap);
  std::fflush(stdout);
}

void SessionClient::pump() {
  link_.tick(session_now_ns());
  RxResult r;
  while (link_.receive_one(session_now_ns(), r)) {
    if (!r.ok() || !r.has_message) continue;
    if (const auto* s = std::get_if<State>(&r.message)) {
      state = *s;
      ++states;
    } else if (const auto* a = std::get_if<Ack>(&r.message)) {
      if (a->request_id == waiting_id_) {
        answered_ = true;
        refused_ = Reason::kNone;
      }
    } else if (const auto* n = std::get_if<Nack>(&r.message)) {
      last_nack = *n;
      ++nacks;
      const std::uint64_t bit = 1ULL << (static_cast<unsigned>(n->reason) & 63U);
      if ((nack_reasons & bit) == 0) {
        say("  controller refused %s %u: %s\n", to_string(static_cast<MsgType>(n->ref_type)),
            n->request_id, explain(n->reason));
      }
      nack_reasons |= bit;
      if (n->ref_type == static_cast<std::uint8_t>(MsgType::kCommand) &&
          n->request_id == waiting_id_) {
        answered_ = true;
        refused_ = n->reason;
      }
    } else if (const auto* f = std::get_if<FaultEvent>(&r.message)) {
      faults.push_back(*f);
      if (f->raised) {
        say("  fault raised: %s (reaction: %s)\n", to_string(f->code), to_string(f->reaction));
      }
    }
  }
}

void SessionClient::go_silent(double seconds) {
  const std::int64_t end = session_now_ns() + static_cast<std::int64_t>(seconds * 1e9);
  RxResult r;
  while (session_now_ns() < end) {
    while (link_.receive_one(session_now_ns(), r)) {
      if (r.ok() && r.has_message && std::holds_alternative<State>(r.message)) {
        state = std::get<State>(r.message);
        ++states;
      }
    }
    link_.wait(1);
  }
}

bool SessionClient::wait_for(const std::function<bool()>& pred, double timeout_s) {
  const std::int64_t end = session_now_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
  while (session_now_ns() < end) {
    pump();
    if (pred()) return true;
    link_.wait(1);
  }
  return false;
}

std::optional<Reason> SessionClient::command(CommandCode code, std::span<const float> args) {
  Command c;
  c.request_id = ++request_id_;
  c.code = code;
  c.arg_count = static_cast<std::uint8_t>(args.size());
  for (std::size_t i = 0; i < args.size() && i < c.args.size(); ++i) c.args[i] = args[i];
  waiting_id_ = c.request_id;
  answered_ = false;
  if (!link_.send(c, session_now_ns()).ok()) return std::nullopt;
  if (!wait_for([this] { return answered_; }, 1.0)) return std::nullopt;
  return refused_;
}

bool SessionClient::goal(const std::array<float, 3>& p, bool valid, float speed_limit_mm_s,
                         std::int64_t sample_time_ns) {
  Goal g;
  g.goal_id = ++goal_id_;
  g.sample_time_ns = sample_time_ns != 0 ? sample_time_ns : session_now_ns();
  g.speed_limit_mm_s = speed_limit_mm_s;
  g.target_valid = valid;
  g.position_mm = p;
  return link_.send(g, session_now_ns()).ok();
}

}  // namespace sonoservo::host
