// Property test: random valid messages of every type survive encode → seal → verify → decode
// through a real endpoint pair. Fixed seed, printed.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include "sonoservo/protocol/endpoint.hpp"
#include "test_random.hpp"

namespace sonoservo::protocol {
namespace {

struct Gen {
  std::mt19937_64 rng;
  float pos() { return std::uniform_real_distribution<float>(-5000.F, 5000.F)(rng); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(rng()); }
  std::int64_t i64() { return static_cast<std::int64_t>(rng() >> 1); }  // timestamps are ≥ 0
  std::uint8_t below(unsigned n) { return static_cast<std::uint8_t>(rng() % n); }
  QuatWxyz quat() {
    std::normal_distribution<float> n(0.F, 1.F);
    QuatWxyz q{n(rng), n(rng), n(rng), n(rng)};
    const float len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (float& c : q) c /= len;
    return q;
  }
};

bool same_rotation(const QuatWxyz& a, const QuatWxyz& b, float tol) {
  float dot = 0.F;
  for (int i = 0; i < 4; ++i) dot += a[i] * b[i];
  return std::abs(std::abs(dot) - 1.F) < tol;
}

TEST(RoundTrip, RandomGoalsThroughEndpoints) {
  const std::uint64_t seed = 0x5050;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  Gen g{std::mt19937_64(seed)};
  test::LinkPair p(test::test_key(), seed);
  ASSERT_TRUE(p.handshake(0));
  std::array<std::uint8_t, kMaxFrame> out{}, reply{};
  for (int i = 0; i < 5000; ++i) {
    Goal m;
    m.goal_id = g.u32();
    m.sample_time_ns = g.i64();
    m.frame = static_cast<FrameId>(g.below(kFrameIdCount));
    m.target_valid = g.below(2) == 1;
    m.has_orientation = g.below(2) == 1;
    m.position_mm = {g.pos(), g.pos(), g.pos()};
    if (m.has_orientation) m.orientation_wxyz = g.quat();
    m.speed_limit_mm_s = static_cast<float>(g.below(200)) * 0.5F;
    const auto s = p.host.send(m, i, out);
    ASSERT_TRUE(s.ok()) << i;
    ASSERT_EQ(s.len, 64U);
    const auto r = p.ctl.receive(std::span(out.data(), s.len), i, reply);
    ASSERT_TRUE(r.ok()) << i;
    const auto& d = std::get<Goal>(r.message);
    EXPECT_EQ(d.goal_id, m.goal_id);
    EXPECT_EQ(d.sample_time_ns, m.sample_time_ns);
    EXPECT_EQ(d.frame, m.frame);
    EXPECT_EQ(d.target_valid, m.target_valid);
    EXPECT_EQ(d.has_orientation, m.has_orientation);
    EXPECT_EQ(d.position_mm, m.position_mm);
    EXPECT_NEAR(d.speed_limit_mm_s, m.speed_limit_mm_s, 0.051F);
    if (m.has_orientation) {
      EXPECT_TRUE(same_rotation(d.orientation_wxyz, m.orientation_wxyz, 1e-6F));
    }
  }
}

TEST(RoundTrip, RandomCommandsAndStates) {
  const std::uint64_t seed = 0xC0FFEE;
  std::printf("seed %llu\n", static_cast<unsigned long long>(seed));
  Gen g{std::mt19937_64(seed)};
  test::LinkPair p(test::test_key(), seed);
  ASSERT_TRUE(p.handshake(0));
  std::array<std::uint8_t, kMaxFrame> out{}, reply{};
  for (int i = 0; i < 2000; ++i) {
    Command c;
    c.request_id = g.u32();
    c.code = static_cast<CommandCode>(1 + g.below(kCommandCodeMax));
    switch (c.code) {
      case CommandCode::kMoveJoint:
        c.arg_count = static_cast<std::uint8_t>(1 + g.below(8));
        break;
      case CommandCode::kMoveCartesian:
        c.arg_count = 3;
        break;
      case CommandCode::kSetPort:
        c.arg_count = 3;
        break;
      default:
        c.arg_count = 0;
    }
    for (std::size_t k = 0; k < c.arg_count; ++k) c.args[k] = g.pos();
    auto s = p.host.send(c, i, out);
    ASSERT_TRUE(s.ok());
    auto r = p.ctl.receive(std::span(out.data(), s.len), i, reply);
    ASSERT_TRUE(r.ok());
    const auto& dc = std::get<Command>(r.message);
    EXPECT_EQ(dc.request_id, c.request_id);
    EXPECT_EQ(dc.code, c.code);
    ASSERT_EQ(dc.arg_count, c.arg_count);
    for (std::size_t k = 0; k < c.arg_count; ++k) EXPECT_EQ(dc.args[k], c.args[k]);

    State st;
    st.time_ns = g.i64();
    st.last_goal_id = g.u32();
    st.active_faults = g.u32() & 0xFFFFU;
    st.mode = static_cast<Mode>(g.below(kModeMax + 1));
    st.flags = g.below(16);
    st.n_joints = g.below(kMaxJoints + 1);
    st.tip_position_mm = {g.pos(), g.pos(), g.pos()};
    st.tip_orientation_wxyz = g.quat();
    st.loop = LoopStats{g.u32(), g.u32(), g.u32(), g.u32(), static_cast<std::uint64_t>(g.i64())};
    for (std::size_t k = 0; k < st.n_joints; ++k) {
      st.joint_position[k] = g.pos() / 1000.F;
      st.joint_velocity[k] = g.pos() / 100.F;
    }
    s = p.ctl.send(st, i, out);
    ASSERT_TRUE(s.ok());
    r = p.host.receive(std::span(out.data(), s.len), i, reply);
    ASSERT_TRUE(r.ok());
    const auto& ds = std::get<State>(r.message);
    EXPECT_EQ(ds.time_ns, st.time_ns);
    EXPECT_EQ(ds.mode, st.mode);
    EXPECT_EQ(ds.active_faults, st.active_faults);
    EXPECT_EQ(ds.tip_orientation_wxyz, st.tip_orientation_wxyz);
    EXPECT_EQ(ds.loop.cycles, st.loop.cycles);
    ASSERT_EQ(ds.n_joints, st.n_joints);
    for (std::size_t k = 0; k < st.n_joints; ++k) {
      EXPECT_EQ(ds.joint_position[k], st.joint_position[k]);
      EXPECT_EQ(ds.joint_velocity[k], st.joint_velocity[k]);
    }
  }
}

}  // namespace
}  // namespace sonoservo::protocol
