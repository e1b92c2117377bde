#include "sonoservo/protocol/replay_window.hpp"

namespace sonoservo::protocol {

ReplayVerdict ReplayWindow::check(std::uint32_t seq) const {
  if (seq == 0) return ReplayVerdict::kInvalid;
  if (seq > newest_) return ReplayVerdict::kFresh;
  const std::uint32_t behind = newest_ - seq;
  if (behind >= kSize) return ReplayVerdict::kTooOld;
  return ((bits_ >> behind) & 1U) != 0 ? ReplayVerdict::kDuplicate : ReplayVerdict::kReordered;
}

void ReplayWindow::accept(std::uint32_t seq) {
  if (seq > newest_) {
    const std::uint32_t shift = seq - newest_;
    bits_ = shift >= kSize ? 0 : bits_ << shift;
    bits_ |= 1U;
    newest_ = seq;
  } else {
    bits_ |= std::uint64_t{1} << (newest_ - seq);
  }
}

}  // namespace sonoservo::protocol
