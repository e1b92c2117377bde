#include "golden.hpp"

#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace sonoservo::test {

using namespace protocol;

std::string golden_path() {
  return std::string(SONOSERVO_VECTORS_DIR) + "/protocol_v1.txt";
}

std::string to_hex(const std::vector<std::uint8_t>& b) {
  static constexpr char kD[] = "0123456789abcdef";
  std::string s;
  for (auto v : b) {
    s.push_back(kD[v >> 4]);
    s.push_back(kD[v & 0xF]);
  }
  return s;
}

std::vector<std::uint8_t> from_hex(const std::string& s, bool& ok) {
  std::vector<std::uint8_t> out;
  ok = s.size() % 2 == 0;
  auto val = [&ok](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    ok = false;
    return 0;
  };
  for (std::size_t i = 0; ok && i + 1 < s.size(); i += 2) {
    out.push_back(static_cast<std::uint8_t>((val(s[i]) << 4) | val(s[i + 1])));
  }
  return out;
}

std::vector<GoldenFrame> load_golden(const std::string& path, std::string& error) {
  std::vector<GoldenFrame> out;
  std::ifstream in(path);
  if (!in) {
    error = "cannot open " + path;
    return out;
  }
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    GoldenFrame f;
    std::string hex;
    if (!(ls >> f.name >> f.dir >> f.time_ns >> hex)) {
      error = path + ":" + std::to_string(lineno) + ": expected 'name dir time_ns hex'";
      return {};
    }
    bool ok = false;
    f.bytes = from_hex(hex, ok);
    if (!ok) {
      error = path + ":" + std::to_string(lineno) + ": bad hex";
      return {};
    }
    out.push_back(std::move(f));
  }
  return out;
}

Command golden_startup() {
  Command c;
  c.request_id = 1;
  c.code = CommandCode::kStartup;
  return c;
}

Goal golden_goal_with_orientation() {
  Goal g;
  g.goal_id = 7;
  g.sample_time_ns = 123456789;
  g.frame = FrameId::kRobotBase;
  g.target_valid = true;
  g.has_orientation = true;
  g.position_mm = {12.5F, -40.25F, 150.0F};
  const float h = std::sqrt(0.5F);
  g.orientation_wxyz = {h, 0.F, h, 0.F};  // 90° about y
  g.speed_limit_mm_s = 20.5F;
  return g;
}

Goal golden_goal_target_lost() {
  Goal g;
  g.goal_id = 8;
  g.sample_time_ns = 163456789;
  g.frame = FrameId::kImage;
  g.target_valid = false;
  g.position_mm = {0.F, 0.F, 0.F};
  return g;
}

Ack golden_ack() {
  Ack a;
  a.request_id = 1;
  a.ref_seq = 2;
  a.ref_type = MsgType::kCommand;
  a.command = static_cast<std::uint8_t>(CommandCode::kStartup);
  a.mode = Mode::kIdle;
  return a;
}

State golden_state() {
  State s;
  s.time_ns = 5'000'000;
  s.last_goal_id = 7;
  s.active_faults = 1U << static_cast<unsigned>(FaultCode::kTargetInvalid);
  s.mode = Mode::kHolding;
  s.flags = state_flags::kHomed | state_flags::kEnabled;
  s.n_joints = 3;
  s.tip_position_mm = {12.0F, -40.0F, 149.5F};
  s.tip_orientation_wxyz = {1.F, 0.F, 0.F, 0.F};
  s.loop = LoopStats{1'000'100, 1'012'000, 1'045'000, 2, 5000};
  s.joint_position = {0.1F, -0.2F, 0.3F};
  s.joint_velocity = {0.0F, 0.5F, -0.25F};
  return s;
}

FaultEvent golden_fault() {
  FaultEvent f;
  f.time_ns = 5'000'000;
  f.active_faults = 1U << static_cast<unsigned>(FaultCode::kTargetInvalid);
  f.value = 0.F;
  f.code = FaultCode::kTargetInvalid;
  f.reaction = Reaction::kHold;
  f.raised = true;
  return f;
}

std::vector<std::uint8_t> golden_nan_goal_payload() {
  Goal g = golden_goal_target_lost();
  g.goal_id = 9;
  std::array<std::uint8_t, kMaxPayload> buf{};
  std::size_t n = 0;
  (void)encode_payload(g, buf, n);
  std::vector<std::uint8_t> p(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  // x position lives at payload offset 14 (docs/protocol.md, GOAL table).
  const std::uint32_t nan_bits = 0x7FC00000U;
  for (int i = 0; i < 4; ++i)
    p[14 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(nan_bits >> (8 * i));
  return p;
}

std::vector<GoldenFrame> run_golden_conversation(Endpoint& host, Endpoint& ctl) {
  std::vector<GoldenFrame> out;
  std::array<std::uint8_t, kMaxFrame> buf{};
  std::array<std::uint8_t, kMaxFrame> reply{};
  auto record = [&out](const char* name, const char* dir, std::int64_t t, const std::uint8_t* p,
                       std::size_t n) {
    out.push_back(GoldenFrame{name, dir, t, std::vector<std::uint8_t>(p, p + n)});
  };
  // Every host frame is delivered to the controller, every controller frame to the host.
  auto to_ctl = [&](const char* name, std::int64_t t, std::size_t n) {
    record(name, "h2c", t, buf.data(), n);
    auto r = ctl.receive(std::span(buf.data(), n), t, reply);
    return r;
  };
  auto to_host = [&](const char* name, std::int64_t t, const std::uint8_t* p, std::size_t n) {
    record(name, "c2h", t, p, n);
    std::array<std::uint8_t, kMaxFrame> scratch{};
    return host.receive(std::span(p, n), t, scratch);
  };

  std::int64_t t = 1'000'000;
  auto r = to_ctl("hello", t, host.poll(t, buf));
  to_host("welcome", t, reply.data(), r.reply_len);
  t += 1'000'000;
  to_ctl("host_heartbeat", t, host.poll(t, buf));
  t += 1'000'000;
  {
    std::array<std::uint8_t, kMaxFrame> hb{};
    const std::size_t n = ctl.poll(t, hb);
    to_host("ctl_heartbeat", t, hb.data(), n);
  }
  t += 1'000'000;
  to_ctl("cmd_startup", t, host.send(golden_startup(), t, buf).len);
  {
    std::array<std::uint8_t, kMaxFrame> f{};
    const auto s = ctl.send(golden_ack(), t, f);
    to_host("ack_startup", t, f.data(), s.len);
  }
  t += 1'000'000;
  to_ctl("goal_orientation", t, host.send(golden_goal_with_orientation(), t, buf).len);
  t += 1'000'000;
  to_ctl("goal_target_lost", t, host.send(golden_goal_target_lost(), t, buf).len);
  {
    std::array<std::uint8_t, kMaxFrame> f{};
    auto s = ctl.send(golden_state(), t, f);
    to_host("state", t, f.data(), s.len);
    s = ctl.send(golden_fault(), t, f);
    to_host("fault", t, f.data(), s.len);
  }
  t += 1'000'000;
  {
    const auto p = golden_nan_goal_payload();
    const auto s = host.send_raw(static_cast<std::uint8_t>(MsgType::kGoal), p, buf);
    auto rr = to_ctl("goal_nan", t, s.len);
    to_host("nack_nan", t, reply.data(), rr.reply_len);
  }
  t += 1'000'000;
  {
    // A frame claiming version 2: the controller answers which versions it speaks.
    std::array<std::uint8_t, kMinFrame> v2{};
    v2[0] = kMagic[0];
    v2[1] = kMagic[1];
    v2[2] = 2;
    v2[3] = static_cast<std::uint8_t>(MsgType::kHeartbeat);
    std::copy(v2.begin(), v2.end(), buf.begin());
    auto rr = to_ctl("version2_probe", t, v2.size());
    to_host("nack_version", t, reply.data(), rr.reply_len);
  }
  return out;
}

}  // namespace sonoservo::test
