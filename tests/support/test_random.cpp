#include "test_random.hpp"

#include <array>

namespace sonoservo::test {
namespace {
// splitmix64: a well-known, tiny mixing function; good enough for test nonces.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}
}  // namespace

void DeterministicBytes::fill(std::span<std::uint8_t> out) {
  for (auto& b : out) {
    b = static_cast<std::uint8_t>(mix(seed_ * 0x100000001B3ULL + counter_++) >> 24);
  }
}

protocol::RandomSource DeterministicBytes::source() {
  return protocol::RandomSource{[](void* ctx, std::span<std::uint8_t> out) {
                                  static_cast<DeterministicBytes*>(ctx)->fill(out);
                                },
                                this};
}

LinkPair::LinkPair(const protocol::Key& key, std::uint64_t seed,
                   const protocol::EndpointConfig& cfg)
    : host_rng(seed),
      ctl_rng(seed + 1000),
      host(protocol::Role::kHost, key, cfg, host_rng.source()),
      ctl(protocol::Role::kController, key, cfg, ctl_rng.source()) {}

bool LinkPair::handshake(std::int64_t now_ns) {
  std::array<std::uint8_t, protocol::kMaxFrame> a{};
  std::array<std::uint8_t, protocol::kMaxFrame> b{};
  std::array<std::uint8_t, protocol::kMaxFrame> c{};
  const std::size_t hello = host.poll(now_ns, a);
  if (hello == 0) return false;
  auto r1 = ctl.receive(std::span(a.data(), hello), now_ns, b);
  if (!r1.ok() || r1.reply_len == 0) return false;
  auto r2 = host.receive(std::span(b.data(), r1.reply_len), now_ns, c);
  if (!r2.ok() || !host.established()) return false;
  const std::size_t hb = host.poll(now_ns, a);
  if (hb == 0) return false;
  auto r3 = ctl.receive(std::span(a.data(), hb), now_ns, c);
  return r3.ok() && r3.session_opened && ctl.established();
}

protocol::Key test_key() {
  protocol::Key k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i);
  return k;
}

}  // namespace sonoservo::test
