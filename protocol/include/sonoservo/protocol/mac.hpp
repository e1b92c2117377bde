// Frame authentication: keyed BLAKE2b (libsodium crypto_generichash) with a 128-bit tag, and the
// derivation of per-direction handshake and session keys from the pre-shared key.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "sonoservo/protocol/types.hpp"

namespace sonoservo::protocol {

using Tag = std::array<std::uint8_t, kTagSize>;

/// A MAC key with the keyed BLAKE2b state precomputed, so each frame costs one compression
/// (the key block is absorbed once here instead of once per frame).
class MacKey {
 public:
  MacKey();
  explicit MacKey(const Key& key) : MacKey() { set(key); }
  void set(const Key& key);
  /// tag = BLAKE2b-128(key, msg).
  void compute(std::span<const std::uint8_t> msg, std::span<std::uint8_t, kTagSize> tag) const;
  /// Constant-time comparison of the computed tag with `tag`.
  [[nodiscard]] bool verify(std::span<const std::uint8_t> msg,
                            std::span<const std::uint8_t, kTagSize> tag) const;

 private:
  // Storage for libsodium's crypto_generichash_state (size checked in mac.cpp), kept opaque so
  // that this header does not pull in <sodium.h>.
  alignas(64) std::array<unsigned char, 384> state_{};
};

/// Keys for one direction of a handshake (HELLO/WELCOME/unauthenticated-trigger NACKs).
Key derive_handshake_key(const Key& psk, Direction dir);

/// Keys for one direction of a session, bound to both nonces and the session id.
Key derive_session_key(const Key& psk, Direction dir, const Nonce& host_nonce,
                       const Nonce& controller_nonce, std::uint32_t session_id);

/// Fills `out` from libsodium's CSPRNG (randombytes_buf).
void random_bytes(std::span<std::uint8_t> out);

/// Initialises libsodium once; returns false if it cannot (callers refuse to start).
bool crypto_init();

}  // namespace sonoservo::protocol
