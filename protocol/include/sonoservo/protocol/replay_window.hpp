// Sliding anti-replay window over 32-bit sequence numbers (as IPsec and WireGuard use): accepts
// each sequence number at most once, tolerates reordering within the window, refuses older ones.
#pragma once

#include <cstdint>

namespace sonoservo::protocol {

enum class ReplayVerdict : std::uint8_t {
  kFresh,      ///< newer than anything seen
  kReordered,  ///< older than the newest, inside the window, not seen before: accepted
  kDuplicate,  ///< seen before: refused
  kTooOld,     ///< older than the window: refused
  kInvalid,    ///< sequence number 0: never sent, refused
};

class ReplayWindow {
 public:
  /// Width of the window: the newest accepted number N and the 63 before it (N−63 … N) can be
  /// told apart; anything older is refused as too old.
  static constexpr std::uint32_t kSize = 64;
  /// Checks seq without recording it.
  [[nodiscard]] ReplayVerdict check(std::uint32_t seq) const;
  /// Records seq (call only after the frame is authenticated and check() accepted it).
  void accept(std::uint32_t seq);
  [[nodiscard]] std::uint32_t newest() const { return newest_; }
  void reset() { newest_ = 0, bits_ = 0; }

 private:
  std::uint32_t newest_ = 0;  ///< highest accepted sequence number, 0 = none yet
  std::uint64_t bits_ = 0;    ///< bit i set: newest_ - i was accepted
};

}  // namespace sonoservo::protocol
