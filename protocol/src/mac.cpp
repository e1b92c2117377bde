#include "sonoservo/protocol/mac.hpp"

#include <sodium.h>

#include <cstring>

#include "sonoservo/protocol/wire.hpp"

namespace sonoservo::protocol {

static_assert(sizeof(crypto_generichash_state) <= 384, "MacKey storage too small");
static_assert(alignof(crypto_generichash_state) <= 64, "MacKey storage under-aligned");
static_assert(kTagSize >= crypto_generichash_BYTES_MIN, "tag shorter than BLAKE2b allows");

MacKey::MacKey() = default;

void MacKey::set(const Key& key) {
  auto* st = reinterpret_cast<crypto_generichash_state*>(state_.data());
  crypto_generichash_init(st, key.data(), key.size(), kTagSize);
}

void MacKey::compute(std::span<const std::uint8_t> msg,
                     std::span<std::uint8_t, kTagSize> tag) const {
  crypto_generichash_state st;
  std::memcpy(&st, state_.data(), sizeof st);
  crypto_generichash_update(&st, msg.data(), msg.size());
  crypto_generichash_final(&st, tag.data(), kTagSize);
}

bool MacKey::verify(std::span<const std::uint8_t> msg,
                    std::span<const std::uint8_t, kTagSize> tag) const {
  Tag expect{};
  compute(msg, expect);
  return sodium_memcmp(expect.data(), tag.data(), kTagSize) == 0;
}

namespace {
constexpr char kLabelH2C[] = "sonoservo/v1/h2c";
constexpr char kLabelC2H[] = "sonoservo/v1/c2h";

const char* label(Direction d) {
  return d == Direction::kHostToController ? kLabelH2C : kLabelC2H;
}
}  // namespace

Key derive_handshake_key(const Key& psk, Direction dir) {
  Key out{};
  crypto_generichash_state st;
  crypto_generichash_init(&st, psk.data(), psk.size(), out.size());
  static constexpr unsigned char kHs[] = "handshake";
  crypto_generichash_update(&st, kHs, sizeof kHs - 1);
  const char* l = label(dir);
  crypto_generichash_update(&st, reinterpret_cast<const unsigned char*>(l), std::strlen(l));
  crypto_generichash_final(&st, out.data(), out.size());
  return out;
}

Key derive_session_key(const Key& psk, Direction dir, const Nonce& host_nonce,
                       const Nonce& controller_nonce, std::uint32_t session_id) {
  Key out{};
  crypto_generichash_state st;
  crypto_generichash_init(&st, psk.data(), psk.size(), out.size());
  static constexpr unsigned char kSs[] = "session";
  crypto_generichash_update(&st, kSs, sizeof kSs - 1);
  const char* l = label(dir);
  crypto_generichash_update(&st, reinterpret_cast<const unsigned char*>(l), std::strlen(l));
  crypto_generichash_update(&st, host_nonce.data(), host_nonce.size());
  crypto_generichash_update(&st, controller_nonce.data(), controller_nonce.size());
  std::array<std::uint8_t, 4> sid{};
  store_u32(sid.data(), session_id);
  crypto_generichash_update(&st, sid.data(), sid.size());
  crypto_generichash_final(&st, out.data(), out.size());
  return out;
}

void random_bytes(std::span<std::uint8_t> out) {
  randombytes_buf(out.data(), out.size());
}

bool crypto_init() {
  return sodium_init() >= 0;
}

}  // namespace sonoservo::protocol
