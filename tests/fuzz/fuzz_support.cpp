#include "fuzz_support.hpp"

#include <array>

namespace sonoservo::fuzz {
namespace {

protocol::Key fuzz_key() {
  protocol::Key k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i * 7 + 1);
  return k;
}

// Deterministic nonces: the fuzzer must see the same session for the same input.
void counter_bytes(void* ctx, std::span<std::uint8_t> out) {
  auto* c = static_cast<std::uint8_t*>(ctx);
  for (auto& b : out) b = static_cast<std::uint8_t>(++*c * 37);
}
std::uint8_t g_host_ctr = 0;
std::uint8_t g_ctl_ctr = 100;

}  // namespace

Session::Session()
    : host(protocol::Role::kHost, fuzz_key(), {},
           protocol::RandomSource{counter_bytes, (g_host_ctr = 0, &g_host_ctr)}),
      ctl(protocol::Role::kController, fuzz_key(), {},
          protocol::RandomSource{counter_bytes, (g_ctl_ctr = 100, &g_ctl_ctr)}) {
  std::array<std::uint8_t, protocol::kMaxFrame> a{}, b{}, c{};
  const std::size_t n = host.poll(0, a);
  const auto r = ctl.receive(std::span(a.data(), n), 0, b);
  host.receive(std::span(b.data(), r.reply_len), 0, c);
  const std::size_t hb = host.poll(0, a);
  ctl.receive(std::span(a.data(), hb), 0, c);
  require(host.established() && ctl.established());
}

}  // namespace sonoservo::fuzz
